-- The DE2bot board of Fall 2011 around SCOMP: KEY0 reset, time base, IO decoder and read
-- mux, switches/keys/LEDs, 7-segment digits, TIMER, LCD controller, sonar and wheel IO.
library ieee;
use ieee.std_logic_1164.all;

entity de2_top is
  generic (
    CLK_HZ        : positive := 100_000;      -- SCOMP's clock (12.5 MHz on the DE2), a multiple of 10_000
    MEM_INIT_FILE : string   := "";           -- SCOMP's memory image (Quartus .mif)
    BOARD_PROFILE : natural range 0 to 2 := 1;  -- 0 course, 1 seed (the default), 2 seed-fixed
    DIVIDER_PHASE : natural  := 0;            -- the 10 Hz/10 kHz divider's count at time 0 (0 .. CLK_HZ/10 - 1)
    WAVE_STATE    : boolean  := true;         -- simulation: SCOMP's state signal for waveforms
    RUNTIME_CFG   : boolean  := false         -- simulation: the divider from the cfg_* ports (timebase)
  );
  port (
    clk_i          : in  std_logic;
    -- DE2 pins
    key_i          : in  std_logic_vector(3 downto 0);   -- KEY3..KEY0, 0 = pressed; KEY0 resets the board
    sw_i           : in  std_logic_vector(17 downto 0);  -- SW17..SW0, 1 = up (SW15..SW0 on the bus)
    ledr_o         : out std_logic_vector(17 downto 0);  -- LEDR15..0 = LEDS, LEDR16 power-fail, LEDR17 WATCHDOG
    ledg_o         : out std_logic_vector(8 downto 0);   -- GLED bits 8..0
    hex0_o         : out std_logic_vector(6 downto 0);   -- 7-segment digits, active low, bit 6 = g .. bit 0 = a
    hex1_o         : out std_logic_vector(6 downto 0);
    hex2_o         : out std_logic_vector(6 downto 0);
    hex3_o         : out std_logic_vector(6 downto 0);
    hex4_o         : out std_logic_vector(6 downto 0);
    hex5_o         : out std_logic_vector(6 downto 0);
    hex6_o         : out std_logic_vector(6 downto 0);
    hex7_o         : out std_logic_vector(6 downto 0);
    lcd_on_o       : out std_logic;
    lcd_rs_o       : out std_logic;
    lcd_rw_o       : out std_logic;
    lcd_en_o       : out std_logic;
    lcd_data_o     : out std_logic_vector(7 downto 0);
    -- the AmigoBot
    di_i           : in  std_logic_vector(10 downto 0);  -- digital inputs DI10..DI0 (XIO bits 13..3)
    lcount_i       : in  std_logic_vector(31 downto 0);  -- raw encoder counts (the plant's)
    rcount_i       : in  std_logic_vector(31 downto 0);
    sonar_sel_o    : out std_logic_vector(2 downto 0);
    sonar_init_o   : out std_logic;
    sonar_echo_i   : in  std_logic;
    lpwm_duty_o    : out std_logic_vector(11 downto 0);
    lpwm_dir_o     : out std_logic;
    rpwm_duty_o    : out std_logic_vector(11 downto 0);
    rpwm_dir_o     : out std_logic;
    watchdog_o     : out std_logic;                      -- toggles at every velocity command (the motor board's)
    -- observation
    lvelcmd_o      : out std_logic_vector(15 downto 0);
    rvelcmd_o      : out std_logic_vector(15 downto 0);
    lvel_o         : out std_logic_vector(15 downto 0);
    rvel_o         : out std_logic_vector(15 downto 0);
    sonaren_o      : out std_logic_vector(7 downto 0);
    sonar_phase_o  : out std_logic_vector(8 downto 0);
    sonar_active_o : out std_logic;
    sonar_pings_o  : out std_logic_vector(15 downto 0);
    rstn_o         : out std_logic;                      -- the synchronised reset SCOMP and the devices see
    pc_o           : out std_logic_vector(9 downto 0);
    ac_o           : out std_logic_vector(15 downto 0);
    ir_o           : out std_logic_vector(15 downto 0);
    fetch_o        : out std_logic;
    io_cycle_o     : out std_logic;                      -- SCOMP's IO strobe (io_cycle/io_write)
    io_write_o     : out std_logic;
    halt_o         : out std_logic;
    dbg_clk_i      : in  std_logic;                      -- memory peek (test benches): RAM port B
    dbg_addr_i     : in  std_logic_vector(9 downto 0);
    dbg_data_o     : out std_logic_vector(15 downto 0);
    lcd_frame_o    : out std_logic;                      -- one clock at each end of an LCD refresh
    -- simulation inputs, with RUNTIME_CFG only: the divider's power-up configuration
    -- (CLK_HZ/10_000, CLK_HZ/10 and the phase's targets: rtl/timebase.vhd)
    cfg_tick_clocks_i   : in natural range 1 to 65535     := 10;
    cfg_period_clocks_i : in natural range 2 to 2**26 - 1 := 10_000;
    cfg_tick_at_i       : in natural range 0 to 65535     := 0;
    cfg_rise_at_i       : in natural range 0 to 2**26 - 1 := 0;
    cfg_fall_at_i       : in natural range 0 to 2**26 - 1 := 5_000
  );
end entity de2_top;

architecture rtl of de2_top is
  signal rstn : std_logic;   -- KEY0 synchronised (board_regs), also the power-on reset

  signal tick_10khz, rise_10hz, fall_10hz : std_logic;

  signal io_addr     : std_logic_vector(7 downto 0);
  signal io_data_out : std_logic_vector(15 downto 0);  -- SCOMP's drive (AC during an OUT, else 0)
  signal io_data_in  : std_logic_vector(15 downto 0);  -- the devices' read mux
  signal live_bus    : std_logic_vector(15 downto 0);  -- what the bus wires carry
  signal io_cycle    : std_logic;
  signal io_write    : std_logic;

  signal cs_switches, cs_leds, cs_timer, cs_xio, cs_sevenseg, cs_sevenseg2 : std_logic;
  signal cs_lcd, cs_gled, cs_robot, cs_sonar                              : std_logic;

  signal timer_count                                   : std_logic_vector(15 downto 0);
  signal regs_rdata, timer_rdata, robot_rdata, sonar_rdata : std_logic_vector(15 downto 0);
  signal regs_ledr : std_logic_vector(17 downto 0);
  signal watchdog  : std_logic;
begin
  rstn_o <= rstn;
  io_cycle_o <= io_cycle;
  io_write_o <= io_write;

  -- LEDR17 shows the WATCHDOG line ("LEDR[17] indicates that the watchdog timer is being
  -- toggled successfully, and it should mimic the condition of the green LED on the robot",
  -- DE2bot.bdf); LEDR16..0 are board_regs'
  ledr_o     <= watchdog & regs_ledr(16 downto 0);
  watchdog_o <= watchdog;

  cpu : entity work.scomp
    generic map (MEM_INIT_FILE => MEM_INIT_FILE, WAVE_STATE => WAVE_STATE)
    port map (
      clk_i      => clk_i,
      rstn_i     => rstn,
      io_addr_o  => io_addr,
      io_data_o  => io_data_out,
      io_data_i  => io_data_in,
      io_cycle_o => io_cycle,
      io_write_o => io_write,
      pc_o       => pc_o,
      ac_o       => ac_o,
      ir_o       => ir_o,
      fetch_o    => fetch_o,
      halt_o     => halt_o,
      dbg_clk_i  => dbg_clk_i,
      dbg_addr_i => dbg_addr_i,
      dbg_data_o => dbg_data_o
    );

  -- the read mux: each device drives x"0000" unless it answers an IN, one driver. Every
  -- device's select includes io_cycle and not io_write, so outside an IN's strobe clock
  -- the OR is x"0000" anyway: the gate changes no value, but it lets the Verilator model
  -- skip the devices' read multiplexers in the other clocks (it evaluates this net at
  -- every clock, for SCOMP's EX_IN and the LCD's live bus)
  timer_rdata <= timer_count when cs_timer = '1' and io_write = '0' else (others => '0');
  io_data_in  <= regs_rdata or timer_rdata or robot_rdata or sonar_rdata when io_cycle = '1' and io_write = '0'
                 else (others => '0');
  live_bus    <= io_data_out or io_data_in;

  time_base : entity work.timebase
    generic map (CLK_HZ => CLK_HZ, DIVIDER_PHASE => DIVIDER_PHASE, RUNTIME_CFG => RUNTIME_CFG)
    port map (clk_i => clk_i, tick_10khz_o => tick_10khz, rise_10hz_o => rise_10hz, fall_10hz_o => fall_10hz,
              cfg_tick_clocks_i => cfg_tick_clocks_i, cfg_period_clocks_i => cfg_period_clocks_i,
              cfg_tick_at_i => cfg_tick_at_i, cfg_rise_at_i => cfg_rise_at_i, cfg_fall_at_i => cfg_fall_at_i);

  decoder : entity work.io_decoder
    generic map (BOARD_PROFILE => BOARD_PROFILE)
    port map (
      io_addr_i      => io_addr,
      io_cycle_i     => io_cycle,
      cs_switches_o  => cs_switches,
      cs_leds_o      => cs_leds,
      cs_timer_o     => cs_timer,
      cs_xio_o       => cs_xio,
      cs_sevenseg_o  => cs_sevenseg,
      cs_sevenseg2_o => cs_sevenseg2,
      cs_lcd_o       => cs_lcd,
      cs_gled_o      => cs_gled,
      cs_robot_o     => cs_robot,
      cs_sonar_o     => cs_sonar
    );

  regs : entity work.board_regs
    port map (
      clk_i         => clk_i,
      rstn_o        => rstn,
      io_write_i    => io_write,
      io_data_i     => io_data_out,
      cs_switches_i => cs_switches,
      cs_leds_i     => cs_leds,
      cs_xio_i      => cs_xio,
      cs_gled_i     => cs_gled,
      sw_i          => sw_i(15 downto 0),
      key_i         => key_i,
      di_i          => di_i,
      ledr_o        => regs_ledr,
      ledg_o        => ledg_o,
      rdata_o       => regs_rdata
    );

  timer_10hz : entity work.timer
    port map (
      clk_i       => clk_i,
      rstn_i      => rstn,
      fall_10hz_i => fall_10hz,
      clear_i     => cs_timer and io_write,
      count_o     => timer_count
    );

  sevenseg : entity work.hex_disp4   -- 0x04: the left four digits, HEX7 the top nibble
    port map (
      clk_i  => clk_i,
      rstn_i => rstn,
      wr_i   => cs_sevenseg and io_write,
      data_i => io_data_out,
      hex0_o => hex4_o,
      hex1_o => hex5_o,
      hex2_o => hex6_o,
      hex3_o => hex7_o
    );

  sevenseg2 : entity work.hex_disp4  -- 0x05: the right four digits (never written in the course profile)
    port map (
      clk_i  => clk_i,
      rstn_i => rstn,
      wr_i   => cs_sevenseg2 and io_write,
      data_i => io_data_out,
      hex0_o => hex0_o,
      hex1_o => hex1_o,
      hex2_o => hex2_o,
      hex3_o => hex3_o
    );

  lcd : entity work.slcd
    generic map (BOARD_PROFILE => BOARD_PROFILE)
    port map (
      clk_i      => clk_i,
      rstn_i     => rstn,
      tick_i     => tick_10khz,
      wr_i       => cs_lcd and io_write,
      io_data_i  => io_data_out,
      live_i     => live_bus(3 downto 0),
      lcd_on_o   => lcd_on_o,
      lcd_rs_o   => lcd_rs_o,
      lcd_rw_o   => lcd_rw_o,
      lcd_en_o   => lcd_en_o,
      lcd_data_o => lcd_data_o,
      frame_o    => lcd_frame_o
    );

  sonars : entity work.sonar
    port map (
      clk_i      => clk_i,
      rstn_i     => rstn,
      tick_i     => tick_10khz,
      cs_i       => cs_sonar,
      io_addr_i  => io_addr(4 downto 0),
      io_write_i => io_write,
      io_data_i  => io_data_out,
      rdata_o    => sonar_rdata,
      sel_o      => sonar_sel_o,
      init_o     => sonar_init_o,
      echo_i     => sonar_echo_i,
      sonaren_o  => sonaren_o,
      phase_o    => sonar_phase_o,
      active_o   => sonar_active_o,
      pings_o    => sonar_pings_o
    );

  wheels : entity work.robot_io
    port map (
      clk_i       => clk_i,
      rstn_i      => rstn,
      rise_10hz_i => rise_10hz,
      cs_i        => cs_robot,
      io_addr_i   => io_addr(3 downto 0),
      io_write_i  => io_write,
      io_data_i   => io_data_out,
      rdata_o     => robot_rdata,
      lcount_i    => lcount_i,
      rcount_i    => rcount_i,
      lpwm_duty_o => lpwm_duty_o,
      rpwm_duty_o => rpwm_duty_o,
      lpwm_dir_o  => lpwm_dir_o,
      rpwm_dir_o  => rpwm_dir_o,
      lvelcmd_o   => lvelcmd_o,
      rvelcmd_o   => rvelcmd_o,
      lvel_o      => lvel_o,
      rvel_o      => rvel_o,
      watchdog_o  => watchdog
    );
end architecture rtl;
