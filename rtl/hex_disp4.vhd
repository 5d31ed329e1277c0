-- Four 7-segment digits behind one IO word (SEVENSEG -> HEX3..HEX0,
-- SEVENSEG2 -> HEX7..HEX4): digit 3 shows bits 15..12, digit 0 bits 3..0.
library ieee;
use ieee.std_logic_1164.all;

entity hex_disp4 is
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
begin
  digit0 : entity work.hex_disp
    port map (clk_i => clk_i, rstn_i => rstn_i, cs_i => cs_i, value_i => data_i(3 downto 0), seg_o => hex0_o);
  digit1 : entity work.hex_disp
    port map (clk_i => clk_i, rstn_i => rstn_i, cs_i => cs_i, value_i => data_i(7 downto 4), seg_o => hex1_o);
  digit2 : entity work.hex_disp
    port map (clk_i => clk_i, rstn_i => rstn_i, cs_i => cs_i, value_i => data_i(11 downto 8), seg_o => hex2_o);
  digit3 : entity work.hex_disp
    port map (clk_i => clk_i, rstn_i => rstn_i, cs_i => cs_i, value_i => data_i(15 downto 12), seg_o => hex3_o);
end architecture rtl;
