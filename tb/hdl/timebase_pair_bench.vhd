-- timebase_pair_bench: rtl/timebase.vhd's generic divider (CLK_HZ, DIVIDER_PHASE) beside its
-- run-time one (RUNTIME_CFG, the same figures on the cfg_* ports), clock for clock for
-- CYCLES clocks; any difference in an enable fails the run (tests/hdl/test_timebase_runtime.py).
-- SKEW is added to the run-time phase (a test proves the comparison can fail).
library ieee;
use ieee.std_logic_1164.all;
use work.timebase_cfg_pkg.all;

entity timebase_pair_bench is
  generic (
    CLK_HZ        : positive := 100_000;
    DIVIDER_PHASE : natural  := 0;
    CYCLES        : positive := 30_000;
    SKEW          : natural  := 0
  );
end entity timebase_pair_bench;

architecture sim of timebase_pair_bench is
  constant T_c  : positive := CLK_HZ / 10_000;
  constant P_c  : positive := CLK_HZ / 10;
  constant PH_c : natural  := (DIVIDER_PHASE + SKEW) mod P_c;
  signal clk : std_logic := '0';
  signal tick_g, rise_g, fall_g, tick_r, rise_r, fall_r : std_logic;
begin
  generic_divider : entity work.timebase
    generic map (CLK_HZ => CLK_HZ, DIVIDER_PHASE => DIVIDER_PHASE)
    port map (clk_i => clk, tick_10khz_o => tick_g, rise_10hz_o => rise_g, fall_10hz_o => fall_g);

  runtime_divider : entity work.timebase
    generic map (RUNTIME_CFG => true)
    port map (clk_i => clk, tick_10khz_o => tick_r, rise_10hz_o => rise_r, fall_10hz_o => fall_r,
              cfg_tick_clocks_i => T_c, cfg_period_clocks_i => P_c,
              cfg_tick_at_i => tick_at(T_c, PH_c), cfg_rise_at_i => rise_at(P_c, PH_c),
              cfg_fall_at_i => fall_at(P_c, PH_c));

  run : process
    variable ticks, rises, falls : natural := 0;
  begin
    for e in 0 to CYCLES - 1 loop
      wait for 5 ns;   -- the clock ending at edge e
      assert tick_g = tick_r and rise_g = rise_r and fall_g = fall_r
        report "timebase_pair_bench: MISMATCH in the clock ending at edge " & integer'image(e) &
               ": generic " & std_logic'image(tick_g) & std_logic'image(rise_g) & std_logic'image(fall_g) &
               ", run-time " & std_logic'image(tick_r) & std_logic'image(rise_r) & std_logic'image(fall_r)
        severity failure;
      if tick_g = '1' then ticks := ticks + 1; end if;
      if rise_g = '1' then rises := rises + 1; end if;
      if fall_g = '1' then falls := falls + 1; end if;
      clk <= '1';
      wait for 5 ns;
      clk <= '0';
    end loop;
    report "timebase_pair_bench: EQUAL over " & integer'image(CYCLES) & " clocks: ticks " &
           integer'image(ticks) & " rises " & integer'image(rises) & " falls " & integer'image(falls);
    wait;
  end process run;
end architecture sim;
