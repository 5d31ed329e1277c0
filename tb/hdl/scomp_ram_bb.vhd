-- scomp_ram (black box): the ports of rtl/scomp_ram.vhd with no body, for the Verilator
-- engine's GHDL conversion only (tb/simulators/verilator.py); Verilator gets tb/hdl/scomp_ram.v.
library ieee;
use ieee.std_logic_1164.all;

entity scomp_ram is
  generic (
    MEM_INIT_FILE : string := ""
  );
  port (
    clk_i      : in  std_logic;
    addr_i     : in  std_logic_vector(9 downto 0);
    we_i       : in  std_logic;
    wdata_i    : in  std_logic_vector(15 downto 0);
    rdata_o    : out std_logic_vector(15 downto 0);
    dbg_clk_i  : in  std_logic;
    dbg_addr_i : in  std_logic_vector(9 downto 0);
    dbg_data_o : out std_logic_vector(15 downto 0)
  );
end entity scomp_ram;

architecture black_box of scomp_ram is
begin
end architecture black_box;
