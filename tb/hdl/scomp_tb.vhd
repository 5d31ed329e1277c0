-- scomp_tb: the bare SCOMP test top for the cocotb benches: the clock made
-- in VHDL (period CLK_PERIOD_NS, so no Python runs per clock), the board's
-- weak pull-down on the IO bus, and a small deterministic test IO device:
--   0xF0..0xF7  eight read/write registers, DEV_REG_RESET_c + i at power-up
--   0xE0        read only: the number of IN strobes (to any address) before
--               this one, modulo 2^16
--   others      unanswered (an IN reads 0x0000: the bus is an OR of enabled drivers)
-- The device is not reset by rstn_i (its state survives CPU resets), so a
-- program restarted by a reset sees new values. tb/models/programs.py models
-- it for the ISS (TestDevice).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity scomp_tb is
  generic (
    MEM_INIT_FILE : string   := "";
    CLK_PERIOD_NS : positive := 10
  );
  port (
    rstn_i     : in  std_logic;                      -- CPU reset, active low (synchronous)
    clk_o      : out std_logic;                      -- the generated clock
    obs_o      : out std_logic_vector(42 downto 0);  -- halt & pc & ir & ac: one read per instruction
    pc_o       : out std_logic_vector(9 downto 0);
    ac_o       : out std_logic_vector(15 downto 0);
    ir_o       : out std_logic_vector(15 downto 0);
    fetch_o    : out std_logic;
    fetch_obs_o : out std_logic;                     -- fetch_o, in the same delta as obs_o
    halt_o     : out std_logic;
    io_addr_o  : out std_logic_vector(7 downto 0);
    io_data_o  : out std_logic_vector(15 downto 0);  -- SCOMP's io_data_o (AC during an OUT)
    io_rdata_o : out std_logic_vector(15 downto 0);  -- the device's read mux (SCOMP's io_data_i)
    io_bus_o   : out std_logic_vector(15 downto 0);  -- the live bus: io_data_o or io_rdata_o
    io_cycle_o : out std_logic;
    io_write_o : out std_logic;
    dbg_clk_i  : in  std_logic;                      -- RAM port B clock (driven from Python)
    dbg_addr_i : in  std_logic_vector(9 downto 0);
    dbg_data_o : out std_logic_vector(15 downto 0)
  );
end entity scomp_tb;

architecture sim of scomp_tb is
  constant DEV_REG_RESET_c : natural := 16#F000#;
  constant DEV_REG_BASE_c  : natural := 16#F0#;
  constant DEV_COUNT_c     : natural := 16#E0#;
  type regs_t is array (0 to 7) of natural range 0 to 65535;

  function reg_init return regs_t is
    variable r : regs_t;
  begin
    for i in r'range loop
      r(i) := DEV_REG_RESET_c + i;
    end loop;
    return r;
  end function reg_init;

  signal clk      : std_logic := '0';
  signal io_data  : std_logic_vector(15 downto 0);  -- SCOMP's output
  signal io_rdata : std_logic_vector(15 downto 0);  -- the device's answer
  signal io_addr  : std_logic_vector(7 downto 0);
  signal io_cycle : std_logic;
  signal io_write : std_logic;
  signal pc       : std_logic_vector(9 downto 0);
  signal ac       : std_logic_vector(15 downto 0);
  signal ir       : std_logic_vector(15 downto 0);
  signal halt     : std_logic;
  signal fetch    : std_logic;
  signal regs     : regs_t := reg_init;
  signal in_count : natural range 0 to 65535 := 0;
begin
  clk   <= not clk after (CLK_PERIOD_NS * 1 ns) / 2;
  clk_o <= clk;

  cpu : entity work.scomp
    generic map (MEM_INIT_FILE => MEM_INIT_FILE)
    port map (
      clk_i => clk, rstn_i => rstn_i,
      io_addr_o => io_addr, io_data_o => io_data, io_data_i => io_rdata,
      io_cycle_o => io_cycle, io_write_o => io_write,
      pc_o => pc, ac_o => ac, ir_o => ir, fetch_o => fetch, halt_o => halt,
      dbg_clk_i => dbg_clk_i, dbg_addr_i => dbg_addr_i, dbg_data_o => dbg_data_o
    );

  pc_o       <= pc;
  ac_o       <= ac;
  ir_o       <= ir;
  halt_o     <= halt;
  fetch_o    <= fetch;
  obs_o      <= halt & pc & ir & ac;
  fetch_obs_o <= fetch;
  io_addr_o  <= io_addr;
  io_data_o  <= io_data;
  io_rdata_o <= io_rdata;
  io_bus_o   <= io_data or io_rdata;
  io_cycle_o <= io_cycle;
  io_write_o <= io_write;

  -- the device answers an IN during its strobe clock; x"0000" otherwise
  device_read : process (io_cycle, io_write, io_addr, regs, in_count)
    variable a_v : natural range 0 to 255;
  begin
    io_rdata <= (others => '0');
    if io_cycle = '1' and io_write = '0' then
      a_v := to_integer(unsigned(io_addr));
      if a_v >= DEV_REG_BASE_c and a_v < DEV_REG_BASE_c + 8 then
        io_rdata <= std_logic_vector(to_unsigned(regs(a_v - DEV_REG_BASE_c), 16));
      elsif a_v = DEV_COUNT_c then
        io_rdata <= std_logic_vector(to_unsigned(in_count, 16));
      end if;
    end if;
  end process device_read;

  -- OUT data and the IN count are taken at the clock edge that ends the strobe
  device_write : process (clk)
    variable a_v : natural range 0 to 255;
  begin
    if rising_edge(clk) and io_cycle = '1' then
      a_v := to_integer(unsigned(io_addr));
      if io_write = '1' then
        if a_v >= DEV_REG_BASE_c and a_v < DEV_REG_BASE_c + 8 then
          regs(a_v - DEV_REG_BASE_c) <= to_integer(unsigned(io_data));
        end if;
      else
        in_count <= (in_count + 1) mod 65536;
      end if;
    end if;
  end process device_write;
end architecture sim;
