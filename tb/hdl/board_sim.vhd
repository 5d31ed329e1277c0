-- Simulation wrapper of the DE2 board: tb/hdl/vl_board_core.vhd (de2_top, the echo model's
-- time base, the sonar echo model: the text the Verilator engine converts too), a clock
-- generated in VHDL (period 1 sec / CLK_HZ), the HD44780 model, the run counters, the
-- plant's probes (the core holds the IO-access monitor too).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use work.timebase_cfg_pkg.all;

entity board_sim is
  generic (
    CLK_HZ        : positive := 100_000;
    MEM_INIT_FILE : string   := "";
    BOARD_PROFILE : natural  := 1;         -- 0 course, 1 seed, 2 seed-fixed
    DIVIDER_PHASE : natural  := 0;         -- the divider's count at time 0 (scomp.iss.devices.divider_phase)
    WAVE_STATE    : boolean  := true;      -- SCOMP's state signal for waveforms (false: about 4 % faster)
    RUNTIME_CFG   : boolean  := false      -- the divider from its cfg_* ports (set here from CLK_HZ and
                                           -- DIVIDER_PHASE): the Verilator build's form, for the lock-step tests
  );
  port (
    -- DE2 pins
    key_i            : in  std_logic_vector(3 downto 0)  := "1111";   -- KEY3..KEY0, 0 = pressed
    sw_i             : in  std_logic_vector(17 downto 0) := (others => '0');
    ledr_o           : out std_logic_vector(17 downto 0);
    ledg_o           : out std_logic_vector(8 downto 0);
    hex0_o           : out std_logic_vector(6 downto 0);
    hex1_o           : out std_logic_vector(6 downto 0);
    hex2_o           : out std_logic_vector(6 downto 0);
    hex3_o           : out std_logic_vector(6 downto 0);
    hex4_o           : out std_logic_vector(6 downto 0);
    hex5_o           : out std_logic_vector(6 downto 0);
    hex6_o           : out std_logic_vector(6 downto 0);
    hex7_o           : out std_logic_vector(6 downto 0);
    lcd_on_o         : out std_logic;
    lcd_rs_o         : out std_logic;
    lcd_rw_o         : out std_logic;
    lcd_en_o         : out std_logic;
    lcd_data_o       : out std_logic_vector(7 downto 0);
    -- the AmigoBot
    di_i             : in  std_logic_vector(10 downto 0) := (others => '0');  -- DI10..DI0 (XIO bits 13..3)
    lcount_i         : in  std_logic_vector(31 downto 0) := (others => '0');  -- raw encoder counts
    rcount_i         : in  std_logic_vector(31 downto 0) := (others => '0');
    echo0_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";  -- 10 kHz ticks from INIT to the echo of
    echo1_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";  -- transducer i's next ping; x"FFFF" = none
    echo2_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";
    echo3_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";
    echo4_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";
    echo5_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";
    echo6_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";
    echo7_ticks_i    : in  std_logic_vector(15 downto 0) := x"FFFF";
    sonar_sel_o      : out std_logic_vector(2 downto 0);
    sonar_init_o     : out std_logic;
    lpwm_duty_o      : out std_logic_vector(11 downto 0);
    lpwm_dir_o       : out std_logic;
    rpwm_duty_o      : out std_logic_vector(11 downto 0);
    rpwm_dir_o       : out std_logic;
    watchdog_toggles_o : out std_logic_vector(15 downto 0);  -- changes of the WATCHDOG line so far (wraps)
    lvelcmd_o        : out std_logic_vector(15 downto 0);
    rvelcmd_o        : out std_logic_vector(15 downto 0);
    lvel_o           : out std_logic_vector(15 downto 0);
    rvel_o           : out std_logic_vector(15 downto 0);
    sonaren_o        : out std_logic_vector(7 downto 0);
    sonar_phase_o    : out std_logic_vector(8 downto 0);
    sonar_active_o   : out std_logic;
    sonar_pings_o    : out std_logic_vector(15 downto 0);
    -- CPU observation
    rstn_o           : out std_logic;
    pc_o             : out std_logic_vector(9 downto 0);
    ac_o             : out std_logic_vector(15 downto 0);
    ir_o             : out std_logic_vector(15 downto 0);
    fetch_o          : out std_logic;
    halt_o           : out std_logic;
    dbg_clk_i        : in  std_logic := '0';                -- memory peek: M[dbg_addr_i] on dbg_data_o after a rising edge
    dbg_addr_i       : in  std_logic_vector(9 downto 0) := (others => '0');
    dbg_data_o       : out std_logic_vector(15 downto 0);
    -- what the LCD shows (HD44780 model), character 0 in bits 127..120
    lcd_line1_o      : out std_logic_vector(127 downto 0);
    lcd_line2_o      : out std_logic_vector(127 downto 0);
    lcd_frames_o     : out std_logic_vector(15 downto 0);   -- full LCD rewrites so far (wraps)
    lcd_writes_o     : out std_logic_vector(31 downto 0);   -- LCD bus writes since power-on
    lcd_violations_o : out std_logic_vector(15 downto 0);   -- LCD timing violations the model counted
    view_changes_o   : out std_logic_vector(15 downto 0);   -- changes of the LEDs, digits or LCD lines so far (wraps)
    -- the IN/OUTs to an IO address with no device (tb/hdl/io_access_monitor.vhd): the table of
    -- addresses with a device (written once, from scomp/board_map.py), the plant step's toggle
    -- (at each boundary); the count since power-on and the first of the current plant step
    io_mapped_i      : in  std_logic_vector(255 downto 0) := (others => '1');
    io_step_i        : in  std_logic := '0';
    io_unmapped_o    : out std_logic_vector(31 downto 0);   -- accesses with no device so far (wraps)
    io_first_edge_o  : out std_logic_vector(31 downto 0);   -- the step's first: its rising edge (mod 2^32)
    io_first_pc_o    : out std_logic_vector(9 downto 0);    -- ... the PC of the IN/OUT
    io_first_addr_o  : out std_logic_vector(7 downto 0);    -- ... its address
    io_first_out_o   : out std_logic;                       -- ... '1' an OUT, '0' an IN
    -- run control and counters (cycles from the first FETCH after reset, frozen once halt_o is set)
    cycles_o         : out std_logic_vector(31 downto 0);   -- valid when done_o, or after toggling sample_i
    instructions_o   : out std_logic_vector(31 downto 0);
    sample_i         : in  std_logic := '0';                -- toggle: refresh cycles_o/instructions_o within a clock
    stop_en_i        : in  std_logic := '0';                -- '1': stop the clock at ...
    stop_cycles_i    : in  std_logic_vector(31 downto 0) := (others => '0');  -- ... the first FETCH at or past this cycle
    stopped_o        : out std_logic;                       -- the clock is stopped there
    done_o           : out std_logic;                       -- stopped_o, or halt_o half a clock later (counters published)
    -- the plant's state, for the waves only (nothing reads them): the co-simulation writes
    -- them at each plant step boundary with the step's inputs when it dumps waves, so one
    -- dump holds the board and the robot on one time base (tb/cosim/waves.py lists them).
    -- Integers: GHDL 2.0's VPI shows no real signals.
    plant_x_mm_i         : in  integer := 0;      -- the robot's pose (course frame)
    plant_y_mm_i         : in  integer := 0;
    plant_heading_cdeg_i : in  integer := 0;      -- hundredths of a degree, -17999 .. 18000
    plant_vl_mm_s_i      : in  integer := 0;      -- the wheels' forward speeds
    plant_vr_mm_s_i      : in  integer := 0;
    plant_dist0_mm_i     : in  integer := 65535;  -- the last ping of sonar i as the board reads it
    plant_dist1_mm_i     : in  integer := 65535;  -- (DISTi in mm; 65535 = no echo)
    plant_dist2_mm_i     : in  integer := 65535;
    plant_dist3_mm_i     : in  integer := 65535;
    plant_dist4_mm_i     : in  integer := 65535;
    plant_dist5_mm_i     : in  integer := 65535;
    plant_dist6_mm_i     : in  integer := 65535;
    plant_dist7_mm_i     : in  integer := 65535;
    plant_section_i      : in  integer := 0;      -- scoring: the section being driven (0 = the first)
    plant_side_mm_i      : in  integer := 0       -- scoring: the side sensor's distance to the followed wall
  );
end entity board_sim;

architecture sim of board_sim is
  constant PERIOD_c : time := 1 sec / CLK_HZ;
  constant HIGH_c   : time := PERIOD_c / 2;
  constant LOW_c    : time := PERIOD_c - HIGH_c;
  -- the divider's configuration for RUNTIME_CFG (rtl/timebase.vhd)
  constant T_c : positive := CLK_HZ / 10_000;
  constant P_c : positive := CLK_HZ / 10;

  signal clk         : std_logic := '0';
  signal stopped     : std_logic;
  signal done        : std_logic;
  signal limit_hi, limit_lo : natural range 0 to 65535 := 0;
  signal lcd_frame   : std_logic;
  signal frames      : natural range 0 to 65535 := 0;
  signal watchdog    : std_logic;
begin
  -- the board (de2_top), the echo model's time base and the echo model: tb/hdl/vl_board_core.vhd,
  -- the same text the Verilator engine converts (here with the divider from the generics)
  board : entity work.vl_board_core
    generic map (CLK_HZ => CLK_HZ, MEM_INIT_FILE => MEM_INIT_FILE, BOARD_PROFILE => BOARD_PROFILE,
                 DIVIDER_PHASE => DIVIDER_PHASE, WAVE_STATE => WAVE_STATE, RUNTIME_CFG => RUNTIME_CFG,
                 IO_EVENTS => true)
    port map (
      cfg_tick_clocks_i => T_c, cfg_period_clocks_i => P_c, cfg_tick_at_i => tick_at(T_c, DIVIDER_PHASE),
      cfg_rise_at_i => rise_at(P_c, DIVIDER_PHASE), cfg_fall_at_i => fall_at(P_c, DIVIDER_PHASE),
      clk_i => clk, key_i => key_i, sw_i => sw_i, ledr_o => ledr_o, ledg_o => ledg_o,
      hex0_o => hex0_o, hex1_o => hex1_o, hex2_o => hex2_o, hex3_o => hex3_o,
      hex4_o => hex4_o, hex5_o => hex5_o, hex6_o => hex6_o, hex7_o => hex7_o,
      lcd_on_o => lcd_on_o, lcd_rs_o => lcd_rs_o, lcd_rw_o => lcd_rw_o, lcd_en_o => lcd_en_o,
      lcd_data_o => lcd_data_o,
      di_i => di_i, lcount_i => lcount_i, rcount_i => rcount_i,
      echo0_ticks_i => echo0_ticks_i, echo1_ticks_i => echo1_ticks_i, echo2_ticks_i => echo2_ticks_i,
      echo3_ticks_i => echo3_ticks_i, echo4_ticks_i => echo4_ticks_i, echo5_ticks_i => echo5_ticks_i,
      echo6_ticks_i => echo6_ticks_i, echo7_ticks_i => echo7_ticks_i,
      sonar_sel_o => sonar_sel_o, sonar_init_o => sonar_init_o,
      lpwm_duty_o => lpwm_duty_o, lpwm_dir_o => lpwm_dir_o, rpwm_duty_o => rpwm_duty_o, rpwm_dir_o => rpwm_dir_o,
      watchdog_o => watchdog,
      lvelcmd_o => lvelcmd_o, rvelcmd_o => rvelcmd_o, lvel_o => lvel_o, rvel_o => rvel_o,
      sonaren_o => sonaren_o, sonar_phase_o => sonar_phase_o, sonar_active_o => sonar_active_o,
      sonar_pings_o => sonar_pings_o,
      rstn_o => rstn_o, pc_o => pc_o, ac_o => ac_o, ir_o => ir_o, fetch_o => fetch_o, halt_o => halt_o,
      dbg_clk_i => dbg_clk_i, dbg_addr_i => dbg_addr_i, dbg_data_o => dbg_data_o, lcd_frame_o => lcd_frame,
      io_mapped_i => io_mapped_i, io_step_i => io_step_i, io_unmapped_o => io_unmapped_o,
      io_first_edge_o => io_first_edge_o, io_first_pc_o => io_first_pc_o, io_first_addr_o => io_first_addr_o,
      io_first_out_o => io_first_out_o
    );

  lcd_module : entity work.hd44780_model
    generic map (CHECK_TIMING => true)
    port map (
      lcd_on_i => lcd_on_o, lcd_rs_i => lcd_rs_o, lcd_rw_i => lcd_rw_o, lcd_en_i => lcd_en_o,
      lcd_data_i => lcd_data_o, line1_o => lcd_line1_o, line2_o => lcd_line2_o,
      writes_o => lcd_writes_o, violations_o => lcd_violations_o
    );

  -- (outputs of de2_top go straight to the ports and are read back from there:
  -- an intermediate signal assignment would cost a process wake on each change)

  -- the stop limit as integers, converted only when it changes (not every clock)
  stop_limit : process (stop_cycles_i)
  begin
    limit_hi <= to_integer(unsigned(to_01(stop_cycles_i(31 downto 16))));
    limit_lo <= to_integer(unsigned(to_01(stop_cycles_i(15 downto 0))));
  end process stop_limit;

  -- The clock, and the run counters as variables of the same process (no extra process
  -- or signal event per clock). Before each rising edge it counts the clock that ends
  -- there: cycles from the first FETCH after reset until halt_o is set, and FETCH clocks
  -- as instructions. With stop_en_i it holds the clock low at the first FETCH whose
  -- cycle number reaches stop_cycles_i. The counter ports are refreshed when the run is
  -- done and whenever sample_i toggles (at the next falling edge). done_o rises when the
  -- clock stops, or at the falling edge after halt_o rose (PC still the JUMP's target).
  clock_and_counters : process
    -- 32-bit counts as two integer halves (integer arithmetic is fast; unsigned is not)
    variable cyc_lo_v, cyc_hi_v, ins_lo_v, ins_hi_v : natural range 0 to 65535 := 0;
    variable running_v : boolean := false;
    variable stop_v    : boolean;
    variable halted_v  : boolean := false;
    variable sample_v  : std_logic := '0';

    procedure publish is
    begin
      cycles_o       <= std_logic_vector(to_unsigned(cyc_hi_v, 16)) & std_logic_vector(to_unsigned(cyc_lo_v, 16));
      instructions_o <= std_logic_vector(to_unsigned(ins_hi_v, 16)) & std_logic_vector(to_unsigned(ins_lo_v, 16));
    end procedure publish;
  begin
    stopped <= '0';
    done    <= '0';
    publish;
    loop
      wait for LOW_c;
      stop_v := false;
      if stop_en_i = '1' and fetch_o = '1' and rstn_o = '1' and halt_o = '0' then
        stop_v := cyc_hi_v > limit_hi or (cyc_hi_v = limit_hi and cyc_lo_v >= limit_lo);
      end if;
      if stop_v then
        if stopped = '0' then
          stopped <= '1';
          done    <= '1';
          publish;
        end if;
      else
        if stopped = '1' then
          stopped <= '0';
          done    <= halt_o;
        end if;
        clk <= '1';
        -- the clock that ends at this edge
        if rstn_o /= '1' then
          if running_v then
            running_v := false;
            cyc_lo_v := 0;
            cyc_hi_v := 0;
            ins_lo_v := 0;
            ins_hi_v := 0;
            publish;
          end if;
        elsif halt_o = '0' and (running_v or fetch_o = '1') then
          running_v := true;
          if cyc_lo_v = 65535 then
            cyc_lo_v := 0;
            cyc_hi_v := (cyc_hi_v + 1) mod 65536;
          else
            cyc_lo_v := cyc_lo_v + 1;
          end if;
          if fetch_o = '1' then
            if ins_lo_v = 65535 then
              ins_lo_v := 0;
              ins_hi_v := (ins_hi_v + 1) mod 65536;
            else
              ins_lo_v := ins_lo_v + 1;
            end if;
          end if;
        end if;
      end if;
      wait for HIGH_c;
      clk <= '0';
      if (halt_o = '1') /= halted_v or sample_i /= sample_v then
        halted_v := halt_o = '1';
        sample_v := sample_i;
        publish;
        if halted_v then
          done <= '1';              -- the counters are published: the run is done
        elsif stopped = '0' then
          done <= '0';
        end if;
      end if;
    end loop;
  end process clock_and_counters;
  stopped_o <= stopped;
  done_o    <= done;

  lcd_frame_counter : process (lcd_frame)   -- simulation only: wakes per LCD frame, not per clock
  begin
    if rising_edge(lcd_frame) then
      frames <= (frames + 1) mod 65536;
    end if;
  end process lcd_frame_counter;
  lcd_frames_o <= std_logic_vector(to_unsigned(frames, 16));

  -- The robot's motor board watches the WATCHDOG line toggle; the plant steps every 5 ms
  -- and would alias a level sampled once a step, so the harness counts the line's
  -- changes (both edges) and the plant compares counts. Simulation only; wakes per change.
  watchdog_counter : process (watchdog)
    variable level_v : std_logic := '0';           -- the line's level after power-up
    variable n_v     : natural range 0 to 65535 := 0;
  begin
    if watchdog /= level_v and (watchdog = '0' or watchdog = '1') then
      level_v := watchdog;
      n_v := (n_v + 1) mod 65536;
    end if;
    watchdog_toggles_o <= std_logic_vector(to_unsigned(n_v, 16));
  end process watchdog_counter;

  -- Counts the changes of what a person sees (LEDs, the eight digits, the LCD's two
  -- lines): the co-simulation reads this one port at each display sample and the
  -- twelve display ports only when it moved. Simulation only; wakes only on a change.
  view_watch : process (ledr_o, ledg_o, hex0_o, hex1_o, hex2_o, hex3_o, hex4_o, hex5_o, hex6_o, hex7_o,
                        lcd_line1_o, lcd_line2_o)
    variable n_v : natural range 0 to 65535 := 0;
  begin
    n_v := (n_v + 1) mod 65536;
    view_changes_o <= std_logic_vector(to_unsigned(n_v, 16));
  end process view_watch;
end architecture sim;
