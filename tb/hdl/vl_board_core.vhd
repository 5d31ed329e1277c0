-- vl_board_core: the board both engines simulate, the same text: de2_top, the echo
-- model's time base and the echo model. tb/hdl/board_sim.vhd (GHDL) adds the clock, the
-- HD44780 model and the run counters around it; for the Verilator engine GHDL converts it
-- (one design) and tb/hdl/vl_board_sim.v adds the same in Verilog. The IO-access monitor
-- (tb/hdl/io_access_monitor.vhd) is here too, so both engines run the same text of it.
-- RUNTIME_CFG (the default, the Verilator engine's): the divider runs from the cfg_* ports
-- (rtl/timebase.vhd), so one build serves every CLK_HZ and DIVIDER_PHASE (vl_board_sim.v
-- sets them from +clk_hz and +divider_phase); else from the generics (GHDL's board_sim).
library ieee;
use ieee.std_logic_1164.all;

entity vl_board_core is
  generic (
    CLK_HZ        : positive := 100_000;   -- without RUNTIME_CFG only
    MEM_INIT_FILE : string   := "";
    BOARD_PROFILE : natural  := 1;
    DIVIDER_PHASE : natural  := 0;         -- without RUNTIME_CFG only
    WAVE_STATE    : boolean  := false;
    RUNTIME_CFG   : boolean  := true;
    IO_EVENTS     : boolean  := false          -- the IO-access monitor's event form (GHDL's board_sim)
  );
  port (
    clk_i : in std_logic;
    key_i : in std_logic_vector(3 downto 0); sw_i : in std_logic_vector(17 downto 0);
    ledr_o : out std_logic_vector(17 downto 0); ledg_o : out std_logic_vector(8 downto 0);
    hex0_o, hex1_o, hex2_o, hex3_o, hex4_o, hex5_o, hex6_o, hex7_o : out std_logic_vector(6 downto 0);
    lcd_on_o, lcd_rs_o, lcd_rw_o, lcd_en_o : out std_logic; lcd_data_o : out std_logic_vector(7 downto 0);
    di_i : in std_logic_vector(10 downto 0);
    lcount_i, rcount_i : in std_logic_vector(31 downto 0);
    -- the echo model's inputs: 10 kHz ticks from INIT to each transducer's echo, x"FFFF" none
    echo0_ticks_i, echo1_ticks_i, echo2_ticks_i, echo3_ticks_i : in std_logic_vector(15 downto 0);
    echo4_ticks_i, echo5_ticks_i, echo6_ticks_i, echo7_ticks_i : in std_logic_vector(15 downto 0);
    sonar_sel_o : out std_logic_vector(2 downto 0); sonar_init_o : out std_logic;
    lpwm_duty_o : out std_logic_vector(11 downto 0); lpwm_dir_o : out std_logic;
    rpwm_duty_o : out std_logic_vector(11 downto 0); rpwm_dir_o : out std_logic;
    watchdog_o : out std_logic;
    lvelcmd_o, rvelcmd_o, lvel_o, rvel_o : out std_logic_vector(15 downto 0);
    sonaren_o : out std_logic_vector(7 downto 0); sonar_phase_o : out std_logic_vector(8 downto 0);
    sonar_active_o : out std_logic; sonar_pings_o : out std_logic_vector(15 downto 0);
    rstn_o : out std_logic; pc_o : out std_logic_vector(9 downto 0);
    ac_o, ir_o : out std_logic_vector(15 downto 0); fetch_o, halt_o : out std_logic;
    dbg_clk_i : in std_logic; dbg_addr_i : in std_logic_vector(9 downto 0);
    dbg_data_o : out std_logic_vector(15 downto 0);
    lcd_frame_o : out std_logic;
    -- the IN/OUTs to an address with no device (tb/hdl/io_access_monitor.vhd, simulation only):
    -- the table of addresses with a device, the plant step's toggle; the count and each step's first
    io_mapped_i : in std_logic_vector(255 downto 0) := (others => '1'); io_step_i : in std_logic := '0';
    io_unmapped_o, io_first_edge_o : out std_logic_vector(31 downto 0);
    io_first_pc_o : out std_logic_vector(9 downto 0); io_first_addr_o : out std_logic_vector(7 downto 0);
    io_first_out_o : out std_logic;
    -- the divider's power-up configuration (constant during a run)
    cfg_tick_clocks_i   : in natural range 1 to 65535     := 10;
    cfg_period_clocks_i : in natural range 2 to 2**26 - 1 := 10_000;
    cfg_tick_at_i       : in natural range 0 to 65535     := 0;
    cfg_rise_at_i       : in natural range 0 to 2**26 - 1 := 0;
    cfg_fall_at_i       : in natural range 0 to 2**26 - 1 := 5_000
  );
end entity vl_board_core;

architecture rtl of vl_board_core is
  signal sonar_sel : std_logic_vector(2 downto 0);
  signal sonar_init, sonar_echo, echo_tick : std_logic;
  signal io_cycle, io_write : std_logic;        -- SCOMP's IO strobe, for the IO-access monitor
begin
  de2 : entity work.de2_top
    generic map (CLK_HZ => CLK_HZ, MEM_INIT_FILE => MEM_INIT_FILE, BOARD_PROFILE => BOARD_PROFILE,
                 DIVIDER_PHASE => DIVIDER_PHASE, WAVE_STATE => WAVE_STATE, RUNTIME_CFG => RUNTIME_CFG)
    port map (
      cfg_tick_clocks_i => cfg_tick_clocks_i, cfg_period_clocks_i => cfg_period_clocks_i,
      cfg_tick_at_i => cfg_tick_at_i, cfg_rise_at_i => cfg_rise_at_i, cfg_fall_at_i => cfg_fall_at_i,
      clk_i => clk_i, key_i => key_i, sw_i => sw_i, ledr_o => ledr_o, ledg_o => ledg_o,
      hex0_o => hex0_o, hex1_o => hex1_o, hex2_o => hex2_o, hex3_o => hex3_o,
      hex4_o => hex4_o, hex5_o => hex5_o, hex6_o => hex6_o, hex7_o => hex7_o,
      lcd_on_o => lcd_on_o, lcd_rs_o => lcd_rs_o, lcd_rw_o => lcd_rw_o, lcd_en_o => lcd_en_o,
      lcd_data_o => lcd_data_o,
      di_i => di_i, lcount_i => lcount_i, rcount_i => rcount_i,
      sonar_sel_o => sonar_sel, sonar_init_o => sonar_init, sonar_echo_i => sonar_echo,
      lpwm_duty_o => lpwm_duty_o, lpwm_dir_o => lpwm_dir_o, rpwm_duty_o => rpwm_duty_o, rpwm_dir_o => rpwm_dir_o,
      watchdog_o => watchdog_o,
      lvelcmd_o => lvelcmd_o, rvelcmd_o => rvelcmd_o, lvel_o => lvel_o, rvel_o => rvel_o,
      sonaren_o => sonaren_o, sonar_phase_o => sonar_phase_o, sonar_active_o => sonar_active_o,
      sonar_pings_o => sonar_pings_o,
      rstn_o => rstn_o, pc_o => pc_o, ac_o => ac_o, ir_o => ir_o, fetch_o => fetch_o, halt_o => halt_o, io_cycle_o => io_cycle, io_write_o => io_write,
      dbg_clk_i => dbg_clk_i, dbg_addr_i => dbg_addr_i, dbg_data_o => dbg_data_o, lcd_frame_o => lcd_frame_o
    );
  -- the board's 10 kHz for the echo model: a second copy of the free-running divider with
  -- the same configuration, as in board_sim
  echo_time_base : entity work.timebase
    generic map (CLK_HZ => CLK_HZ, DIVIDER_PHASE => DIVIDER_PHASE, RUNTIME_CFG => RUNTIME_CFG)
    port map (clk_i => clk_i, tick_10khz_o => echo_tick, rise_10hz_o => open, fall_10hz_o => open,
              cfg_tick_clocks_i => cfg_tick_clocks_i, cfg_period_clocks_i => cfg_period_clocks_i,
              cfg_tick_at_i => cfg_tick_at_i, cfg_rise_at_i => cfg_rise_at_i, cfg_fall_at_i => cfg_fall_at_i);

  -- the transducers' echo (tb/hdl/echo_model.vhd, as in board_sim)
  echoes : entity work.echo_model
    port map (
      clk_i => clk_i, tick_i => echo_tick, sel_i => sonar_sel, init_i => sonar_init, echo_o => sonar_echo,
      echo0_ticks_i => echo0_ticks_i, echo1_ticks_i => echo1_ticks_i, echo2_ticks_i => echo2_ticks_i,
      echo3_ticks_i => echo3_ticks_i, echo4_ticks_i => echo4_ticks_i, echo5_ticks_i => echo5_ticks_i,
      echo6_ticks_i => echo6_ticks_i, echo7_ticks_i => echo7_ticks_i
    );
  sonar_sel_o  <= sonar_sel;
  sonar_init_o <= sonar_init;

  -- the IN/OUTs to an address with no device on this board (the harness's, not the board's)
  io_monitor : entity work.io_access_monitor
    generic map (EVENTS => IO_EVENTS, CLK_HZ => CLK_HZ)
    port map (
      clk_i => clk_i, rstn_i => rstn_o, fetch_i => fetch_o, ir_i => ir_o, pc_i => pc_o,
      io_cycle_i => io_cycle, io_write_i => io_write,
      mapped_i => io_mapped_i, step_i => io_step_i,
      count_o => io_unmapped_o, first_edge_o => io_first_edge_o, first_pc_o => io_first_pc_o,
      first_addr_o => io_first_addr_o, first_out_o => io_first_out_o
    );
end architecture rtl;
