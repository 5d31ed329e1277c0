-- One 7-segment digit of the DE2 (HEX_DISP): a 4-bit value latched on the clock
-- edge that ends its chip-select clock, shown as 0-9A-F, segments active low.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity hex_disp is
  port (
    clk_i   : in  std_logic;
    rstn_i  : in  std_logic;                     -- synchronous, active low: value 0 (shows "0")
    cs_i    : in  std_logic;                     -- chip select (one clock, qualified by IO_CYCLE and OUT)
    value_i : in  std_logic_vector(3 downto 0);  -- the nibble on the bus
    seg_o   : out std_logic_vector(6 downto 0)   -- bit 6 = g .. bit 0 = a, '0' = segment lit
  );
end entity hex_disp;

architecture rtl of hex_disp is
  signal value : natural range 0 to 15 := 0;

  type seg_table_t is array (0 to 15) of std_logic_vector(6 downto 0);
  -- gfedcba, active low
  constant SEGMENTS_c : seg_table_t := (
    "1000000", "1111001", "0100100", "0110000",   -- 0 1 2 3
    "0011001", "0010010", "0000010", "1111000",   -- 4 5 6 7
    "0000000", "0010000", "0001000", "0000011",   -- 8 9 A b
    "1000110", "0100001", "0000110", "0001110");  -- C d E F
begin
  latch_value : process (clk_i)
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        value <= 0;
      elsif cs_i = '1' then
        value <= to_integer(unsigned(to_01(value_i)));
      end if;
    end if;
  end process latch_value;

  seg_o <= SEGMENTS_c(value);
end architecture rtl;
