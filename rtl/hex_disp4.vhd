-- Four 7-segment digits behind one IO word (SEVENSEG -> HEX3..HEX0,
-- SEVENSEG2 -> HEX7..HEX4): digit 3 shows bits 15..12, digit 0 bits 3..0.
library ieee;
use ieee.std_logic_1164.all;

entity hex_disp4 is
  generic (
    SIM_EVENT_DRIVEN : boolean := false   -- simulation only: see hex_disp
  );
  port (
    clk_i  : in  std_logic;
    rstn_i : in  std_logic;                      -- synchronous, active low: all digits "0"
    cs_i   : in  std_logic;                      -- chip select of the OUT (one clock)
    data_i : in  std_logic_vector(15 downto 0);  -- IO_DATA
    hex0_o : out std_logic_vector(6 downto 0);   -- bits 3..0
    hex1_o : out std_logic_vector(6 downto 0);   -- bits 7..4
    hex2_o : out std_logic_vector(6 downto 0);   -- bits 11..8
    hex3_o : out std_logic_vector(6 downto 0)    -- bits 15..12
  );
end entity hex_disp4;

architecture rtl of hex_disp4 is
  signal segments : std_logic_vector(27 downto 0);
begin
  digits : entity work.hex_disp
    generic map (DIGITS => 4, SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN)
    port map (clk_i => clk_i, rstn_i => rstn_i, cs_i => cs_i, value_i => data_i, seg_o => segments);

  hex0_o <= segments(6 downto 0);
  hex1_o <= segments(13 downto 7);
  hex2_o <= segments(20 downto 14);
  hex3_o <= segments(27 downto 21);
end architecture rtl;
