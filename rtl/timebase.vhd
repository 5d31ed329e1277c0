-- Time base of the DE2bot: the free-running 10 kHz and 10 Hz of the board's divider as
-- one-clock enables of SCOMP's clock; no reset, phase at time 0 from DIVIDER_PHASE.
--
-- RUNTIME_CFG (simulation builds that serve every clock and seed, the Verilator engine):
-- the divider's lengths and its power-up phase come from the cfg_* ports instead of the
-- generics. The 2011 divider has no reset and KEY0 never touches it; its power-up state
-- is a simulation input, fixed for the whole run (the simulator sets the ports before
-- the first clock edge, as an FPGA's configuration sets its registers' power-up
-- values). The counters then power up at 0 and the enables compare them with targets
-- derived from the phase: the same enables, clock for clock, as the generic version
-- (tests/hdl/test_timebase_runtime.py runs both side by side).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity timebase is
  generic (
    CLK_HZ        : positive := 100_000;  -- SCOMP's clock; a multiple of 10_000
    DIVIDER_PHASE : natural  := 0;        -- 0 .. CLK_HZ/10 - 1: the divider's count at time 0
    RUNTIME_CFG   : boolean  := false     -- true: CLK_HZ and DIVIDER_PHASE are ignored, cfg_* rule
  );
  port (
    clk_i        : in  std_logic;
    -- with RUNTIME_CFG only (constant during a run): T = CLK_HZ / 10_000, P = CLK_HZ / 10,
    -- the phase (< P) and the phase mod T
    cfg_tick_clocks_i   : in natural range 1 to 65535     := 10;
    cfg_period_clocks_i : in natural range 2 to 2**26 - 1 := 10_000;
    cfg_phase_i         : in natural range 0 to 2**26 - 1 := 0;
    cfg_tick_phase_i    : in natural range 0 to 65535     := 0;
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
    -- where the counts stand when (e + phase) mod T = 0, mod P = 0 and mod P = P/2
    signal tick_at, rise_at, fall_at : natural range 0 to 2**26 - 1;
    -- P/2 as a shift: the netlist of an integer / 2 is a signed division, and the Verilator
    -- engine evaluates these nets at every clock (GHDL once: the ports never change)
    signal half_period : natural range 0 to 2**25 - 1;
  begin
    half_period <= to_integer(shift_right(to_unsigned(cfg_period_clocks_i, 26), 1));
    tick_at <= 0 when cfg_tick_phase_i = 0 else cfg_tick_clocks_i - cfg_tick_phase_i;
    rise_at <= 0 when cfg_phase_i = 0 else cfg_period_clocks_i - cfg_phase_i;
    fall_at <= half_period - cfg_phase_i when cfg_phase_i <= half_period
               else cfg_period_clocks_i + half_period - cfg_phase_i;

    divider : process (clk_i)
    begin
      if rising_edge(clk_i) then
        if tick_count >= cfg_tick_clocks_i - 1 then
          tick_count <= 0;
        else
          tick_count <= tick_count + 1;
        end if;
        if period_count >= cfg_period_clocks_i - 1 then
          period_count <= 0;
        else
          period_count <= period_count + 1;
        end if;
      end if;
    end process divider;

    tick_10khz_o <= bit_of(tick_count = tick_at);
    rise_10hz_o  <= bit_of(period_count = rise_at);
    fall_10hz_o  <= bit_of(period_count = fall_at);
  end generate runtime;
end architecture rtl;
