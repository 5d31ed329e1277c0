-- TIMER (IO 0x02): a 16-bit counter at 10 Hz divided from CLK_HZ; any OUT clears
-- it and its prescaler. An IN strobed in cycle c reads ((c - c0) / (CLK_HZ/10)) mod 65536.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity timer is
  generic (
    CLK_HZ : positive := 100_000  -- must be a multiple of 10
  );
  port (
    clk_i   : in  std_logic;
    rstn_i  : in  std_logic;                      -- synchronous, active low: count and prescaler 0
    clear_i : in  std_logic;                      -- OUT to TIMER: count and prescaler 0 at this edge
    count_o : out std_logic_vector(15 downto 0) := (others => '0')  -- the count, valid during every clock
  );
end entity timer;

architecture rtl of timer is
  constant TICK_CLOCKS_c : positive := CLK_HZ / 10;  -- clocks per 0.1 s
begin
  assert CLK_HZ mod 10 = 0
    report "timer: CLK_HZ (" & integer'image(CLK_HZ) & ") must be a multiple of 10"
    severity failure;

  -- the prescaler is a variable: it changes every clock, and a signal would cost an event each time
  divider_10hz : process (clk_i)
    variable prescaler_v : natural range 0 to TICK_CLOCKS_c - 1 := 0;
    variable count_v     : natural range 0 to 65535 := 0;
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' or clear_i = '1' then
        prescaler_v := 0;
        if count_v /= 0 then
          count_v := 0;
          count_o <= (others => '0');
        end if;
      elsif prescaler_v = TICK_CLOCKS_c - 1 then
        prescaler_v := 0;
        count_v     := (count_v + 1) mod 65536;
        count_o     <= std_logic_vector(to_unsigned(count_v, 16));
      else
        prescaler_v := prescaler_v + 1;
      end if;
    end if;
  end process divider_10hz;
end architecture rtl;
