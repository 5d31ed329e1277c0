-- Time base of the DE2bot: the free-running 10 kHz and 10 Hz of the board's divider as
-- one-clock enables of SCOMP's clock; no reset, phase at time 0 from DIVIDER_PHASE.
--
-- RUNTIME_CFG (simulation builds that serve every clock and seed, the Verilator engine):
-- the divider's lengths and its power-up phase come from the cfg_* ports instead of the
-- generics. The 2011 divider has no reset and KEY0 never touches it; its power-up state
-- is a simulation input, fixed for the whole run (the simulator sets the ports before
-- the first clock edge, as an FPGA's configuration sets its registers' power-up
-- values). The counters then power up at 0 and the enables compare them with targets
-- derived from the phase (timebase_cfg_pkg below): the same enables, clock for clock, as
-- the generic version (tests/hdl/test_timebase_runtime.py runs both side by side). The
-- targets come in on ports, computed once by whoever sets the configuration: computed
-- here, from the phase, they were nets the Verilator engine evaluated at every clock.
library ieee;
use ieee.std_logic_1164.all;

package timebase_cfg_pkg is
  -- where the counts e mod T and e mod P stand in the clock ending at edge e with
  -- (e + phase) mod T = 0 (the tick), (e + phase) mod P = 0 (the rise) and = P/2 (the fall);
  -- T = CLK_HZ / 10_000, P = CLK_HZ / 10, phase < P (tb/hdl/vl_board_sim.v has the same
  -- three formulas in Verilog)
  function tick_at(tick_clocks, phase : natural) return natural;
  function rise_at(period_clocks, phase : natural) return natural;
  function fall_at(period_clocks, phase : natural) return natural;
end package timebase_cfg_pkg;

package body timebase_cfg_pkg is
  function tick_at(tick_clocks, phase : natural) return natural is
  begin
    return (tick_clocks - phase mod tick_clocks) mod tick_clocks;
  end function tick_at;

  function rise_at(period_clocks, phase : natural) return natural is
  begin
    return (period_clocks - phase) mod period_clocks;
  end function rise_at;

  function fall_at(period_clocks, phase : natural) return natural is
  begin
    return (period_clocks + period_clocks / 2 - phase) mod period_clocks;
  end function fall_at;
end package body timebase_cfg_pkg;

library ieee;
use ieee.std_logic_1164.all;

entity timebase is
  generic (
    CLK_HZ        : positive := 100_000;  -- SCOMP's clock; a multiple of 10_000
    DIVIDER_PHASE : natural  := 0;        -- 0 .. CLK_HZ/10 - 1: the divider's count at time 0
    RUNTIME_CFG   : boolean  := false     -- true: CLK_HZ and DIVIDER_PHASE are ignored, cfg_* rule
  );
  port (
    clk_i        : in  std_logic;
    -- with RUNTIME_CFG only (constant during a run): T = CLK_HZ / 10_000, P = CLK_HZ / 10,
    -- and the targets of the phase (timebase_cfg_pkg: tick_at(T, phase), rise_at(P, phase),
    -- fall_at(P, phase); the defaults are phase 0's)
    cfg_tick_clocks_i   : in natural range 1 to 65535     := 10;
    cfg_period_clocks_i : in natural range 2 to 2**26 - 1 := 10_000;
    cfg_tick_at_i       : in natural range 0 to 65535     := 0;
    cfg_rise_at_i       : in natural range 0 to 2**26 - 1 := 0;
    cfg_fall_at_i       : in natural range 0 to 2**26 - 1 := 5_000;
    tick_10khz_o : out std_logic;   -- high in the clock ending at edge e iff (e + DIVIDER_PHASE) mod T = 0
    rise_10hz_o  : out std_logic;   -- ... iff (e + DIVIDER_PHASE) mod P = 0
    fall_10hz_o  : out std_logic    -- ... iff (e + DIVIDER_PHASE) mod P = P/2
  );
end entity timebase;

architecture rtl of timebase is
  constant TICK_CLOCKS_c   : positive := CLK_HZ / 10_000;  -- T: clocks per 10 kHz tick
  constant PERIOD_CLOCKS_c : positive := CLK_HZ / 10;      -- P: clocks per 10 Hz period

  function bit_of(b : boolean) return std_logic is
  begin
    if b then
      return '1';
    end if;
    return '0';
  end function bit_of;

begin
  fixed : if not RUNTIME_CFG generate
    -- the enables as registers; their values in the clock ending at edge 0
    signal tick_r : std_logic := bit_of(DIVIDER_PHASE mod TICK_CLOCKS_c = 0);
    signal rise_r : std_logic := bit_of(DIVIDER_PHASE mod PERIOD_CLOCKS_c = 0);
    signal fall_r : std_logic := bit_of(DIVIDER_PHASE mod PERIOD_CLOCKS_c = PERIOD_CLOCKS_c / 2);
  begin
    assert CLK_HZ mod 10_000 = 0
      report "timebase: CLK_HZ (" & integer'image(CLK_HZ) & ") must be a multiple of 10000"
      severity failure;
    assert DIVIDER_PHASE < PERIOD_CLOCKS_c
      report "timebase: DIVIDER_PHASE (" & integer'image(DIVIDER_PHASE) & ") must be below CLK_HZ/10"
      severity failure;

    -- No reset: KEY0 does not touch the divider. The counts are variables (registers in
    -- synthesis): they move every clock, and as signals they would cost GHDL an event each.
    divider : process (clk_i)
      -- (e + DIVIDER_PHASE) mod T and mod P for the clock ending at the next edge e
      variable tick_pos_v   : natural range 0 to TICK_CLOCKS_c - 1   := DIVIDER_PHASE mod TICK_CLOCKS_c;
      variable period_pos_v : natural range 0 to PERIOD_CLOCKS_c - 1 := DIVIDER_PHASE mod PERIOD_CLOCKS_c;
    begin
      if rising_edge(clk_i) then
        if tick_pos_v = TICK_CLOCKS_c - 1 then
          tick_pos_v := 0;
        else
          tick_pos_v := tick_pos_v + 1;
        end if;
        if period_pos_v = PERIOD_CLOCKS_c - 1 then
          period_pos_v := 0;
        else
          period_pos_v := period_pos_v + 1;
        end if;
        tick_r <= bit_of(tick_pos_v = 0);
        rise_r <= bit_of(period_pos_v = 0);
        fall_r <= bit_of(period_pos_v = PERIOD_CLOCKS_c / 2);
      end if;
    end process divider;

    tick_10khz_o <= tick_r;
    rise_10hz_o  <= rise_r;
    fall_10hz_o  <= fall_r;
  end generate fixed;

  runtime : if RUNTIME_CFG generate
    -- e mod T and e mod P in the clock ending at edge e (power-up 0: edge 0 ends clock 0)
    signal tick_count   : natural range 0 to 65535     := 0;
    signal period_count : natural range 0 to 2**26 - 1 := 0;
  begin
    -- the wraps test equality: from 0, with the lengths fixed for the run, a count never
    -- passes its length - 1 (an equality is cheaper for the Verilator engine than an
    -- integer's signed compare)
    divider : process (clk_i)
    begin
      if rising_edge(clk_i) then
        if tick_count = cfg_tick_clocks_i - 1 then
          tick_count <= 0;
        else
          tick_count <= tick_count + 1;
        end if;
        if period_count = cfg_period_clocks_i - 1 then
          period_count <= 0;
        else
          period_count <= period_count + 1;
        end if;
      end if;
    end process divider;

    tick_10khz_o <= bit_of(tick_count = cfg_tick_at_i);
    rise_10hz_o  <= bit_of(period_count = cfg_rise_at_i);
    fall_10hz_o  <= bit_of(period_count = cfg_fall_at_i);
  end generate runtime;
end architecture rtl;
