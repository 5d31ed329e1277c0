-- HEX_DISP: 7-segment digit(s) of the DE2. Each digit's 4-bit value is latched on the
-- clock edge that ends its chip-select clock and shown as 0-9A-F, segments active low.
-- DIGITS > 1 latches several digits with one chip select (one register, for speed).
-- SIM_EVENT_DRIVEN (simulation only, not synthesizable): the register's process sleeps
-- until the chip select or the reset is active instead of waking at every clock edge;
-- the same value at every clock edge (tests/test_board_event_driven.py).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity hex_disp is
  generic (
    DIGITS           : positive := 1;
    SIM_EVENT_DRIVEN : boolean  := false   -- simulation only: sleep while idle (see above)
  );
  port (
    clk_i   : in  std_logic;
    rstn_i  : in  std_logic;                                -- synchronous, active low: value 0 (shows "0")
    cs_i    : in  std_logic;                                -- chip select (one clock, qualified by IO_CYCLE and OUT)
    value_i : in  std_logic_vector(4 * DIGITS - 1 downto 0);  -- digit i shows bits 4i+3..4i
    seg_o   : out std_logic_vector(7 * DIGITS - 1 downto 0)   -- digit i on bits 7i+6..7i: g..a, '0' = lit
  );
end entity hex_disp;

architecture rtl of hex_disp is
  type seg_table_t is array (0 to 15) of std_logic_vector(6 downto 0);
  -- gfedcba, active low
  constant SEGMENTS_c : seg_table_t := (
    "1000000", "1111001", "0100100", "0110000",   -- 0 1 2 3
    "0011001", "0010010", "0000010", "1111000",   -- 4 5 6 7
    "0000000", "0010000", "0001000", "0000011",   -- 8 9 A b
    "1000110", "0100001", "0000110", "0001110");  -- C d E F

  function segments(v : std_logic_vector(4 * DIGITS - 1 downto 0)) return std_logic_vector is
    variable seg_v : std_logic_vector(7 * DIGITS - 1 downto 0);
  begin
    for i in 0 to DIGITS - 1 loop
      seg_v(7 * i + 6 downto 7 * i) := SEGMENTS_c(to_integer(unsigned(v(4 * i + 3 downto 4 * i))));
    end loop;
    return seg_v;
  end function segments;

  signal value : std_logic_vector(4 * DIGITS - 1 downto 0) := (others => '0');
begin
  clocked : if not SIM_EVENT_DRIVEN generate
    latch_value : process (clk_i)
    begin
      if rising_edge(clk_i) then
        if rstn_i = '0' then
          value <= (others => '0');
        elsif cs_i = '1' then
          value <= to_01(value_i);
        end if;
      end if;
    end process latch_value;
  end generate clocked;

  -- The same register, awake only at the clock edges where it may change: while cs_i or
  -- the reset is active it waits for the next rising edge; otherwise it sleeps until one
  -- of them is, then waits for the next rising edge (or takes this one when the enable
  -- rose in the very delta of the edge, as a clocked process would see it).
  event_driven : if SIM_EVENT_DRIVEN generate
    latch_value : process
    begin
      if rstn_i = '0' or cs_i = '1' then
        wait until rising_edge(clk_i);
      else
        wait until rstn_i = '0' or cs_i = '1';
        if not rising_edge(clk_i) then
          wait until rising_edge(clk_i);
        end if;
      end if;
      if rstn_i = '0' then
        value <= (others => '0');
      elsif cs_i = '1' then
        value <= to_01(value_i);
      end if;
    end process latch_value;
  end generate event_driven;

  seg_o <= segments(value);
end architecture rtl;
