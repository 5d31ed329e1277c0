-- TIMER (IO 0x02): a 16-bit count of the free-running 10 Hz's falling edges, wrapping;
-- an OUT or KEY0 clears it, neither touches the divider (rtl/timebase.vhd).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity timer is
  port (
    clk_i       : in  std_logic;
    rstn_i      : in  std_logic;                      -- synchronous, active low: count 0
    fall_10hz_i : in  std_logic;                      -- one clock at each falling edge of the 10 Hz
    clear_i     : in  std_logic;                      -- an OUT to TIMER (its strobe clock): count 0 at its end
    count_o     : out std_logic_vector(15 downto 0)   -- the count, valid during every clock
  );
end entity timer;

architecture rtl of timer is
  signal count : natural range 0 to 65535 := 0;
begin
  -- the clear wins over a 10 Hz edge in the same clock (on the board the OUT held the
  -- counter in its asynchronous clear for the whole strobe clock)
  counter : process (clk_i)
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' or clear_i = '1' then
        count <= 0;
      elsif fall_10hz_i = '1' then
        count <= (count + 1) mod 65536;       -- wraps
      end if;
    end if;
  end process counter;

  count_o <= std_logic_vector(to_unsigned(count, 16));
end architecture rtl;
