-- The DE2 board around SCOMP: KEY0 reset, IO decoder, switches, keys, LEDs, eight
-- 7-segment digits, TIMER, the LCD controller and the AmigoBot's IO registers, on
-- SCOMP's IO bus with its weak pull-down. Every DE2 pin used is a port.
-- SIM_EVENT_DRIVEN (simulation only, not synthesizable; tb/hdl/board_sim.vhd sets it):
-- the devices whose registers change only on an IO strobe or a reset (board_regs,
-- hex_disp, robot_io) sleep in between instead of waking at every clock edge, and the
-- read driver leaves the 0 bits of an IN's word at the pull-down's 'L'. SCOMP and every
-- pin see the same values clock for clock (tests/test_board_event_driven.py).
library ieee;
use ieee.std_logic_1164.all;

entity de2_top is
  generic (
    CLK_HZ           : positive := 100_000;  -- the system clock (12.5 MHz on the lab's DE2)
    MEM_INIT_FILE    : string   := "";       -- SCOMP's memory image (Quartus .mif)
    LCD_FAST_SIM     : boolean  := false;    -- the LCD controller's simulation shortcut
    SIM_EVENT_DRIVEN : boolean  := false;    -- simulation only: devices sleep while idle (see above)
    WAVE_STATE       : boolean  := true      -- simulation: SCOMP's state signal for waveforms (scomp)
  );
  port (
    clk_i      : in  std_logic;
    -- DE2 pins
    key_i      : in  std_logic_vector(3 downto 0);   -- KEY3..KEY0, 0 = pressed; KEY0 resets SCOMP
    sw_i       : in  std_logic_vector(17 downto 0);  -- SW17..SW0, 1 = up (SW15..SW0 on the bus)
    ledr_o     : out std_logic_vector(17 downto 0);  -- LEDR17..LEDR0 (LEDS drives 15..0)
    ledg_o     : out std_logic_vector(8 downto 0);   -- LEDG8..LEDG0 (GLED drives 7..0)
    hex0_o     : out std_logic_vector(6 downto 0);   -- 7-segment digits, active low, bit 6 = g .. bit 0 = a
    hex1_o     : out std_logic_vector(6 downto 0);
    hex2_o     : out std_logic_vector(6 downto 0);
    hex3_o     : out std_logic_vector(6 downto 0);
    hex4_o     : out std_logic_vector(6 downto 0);
    hex5_o     : out std_logic_vector(6 downto 0);
    hex6_o     : out std_logic_vector(6 downto 0);
    hex7_o     : out std_logic_vector(6 downto 0);
    lcd_on_o   : out std_logic;
    lcd_rs_o   : out std_logic;
    lcd_rw_o   : out std_logic;
    lcd_en_o   : out std_logic;
    lcd_data_o : out std_logic_vector(7 downto 0);
    -- the AmigoBot (the plant writes and reads these at its own rate)
    dist0_i    : in  std_logic_vector(15 downto 0);
    dist1_i    : in  std_logic_vector(15 downto 0);
    dist2_i    : in  std_logic_vector(15 downto 0);
    dist3_i    : in  std_logic_vector(15 downto 0);
    dist4_i    : in  std_logic_vector(15 downto 0);
    dist5_i    : in  std_logic_vector(15 downto 0);
    dist6_i    : in  std_logic_vector(15 downto 0);
    dist7_i    : in  std_logic_vector(15 downto 0);
    lpos_i     : in  std_logic_vector(31 downto 0);
    rpos_i     : in  std_logic_vector(31 downto 0);
    lvel_i     : in  std_logic_vector(15 downto 0);
    rvel_i     : in  std_logic_vector(15 downto 0);
    lvelcmd_o  : out std_logic_vector(15 downto 0);
    rvelcmd_o  : out std_logic_vector(15 downto 0);
    sonaren_o  : out std_logic_vector(7 downto 0);
    -- observation (test bench only)
    rstn_o      : out std_logic;                      -- the synchronised reset SCOMP and the devices see
    pc_o        : out std_logic_vector(9 downto 0);
    ac_o        : out std_logic_vector(15 downto 0);
    ir_o        : out std_logic_vector(15 downto 0);
    fetch_o     : out std_logic;
    halt_o      : out std_logic;
    dbg_addr_i  : in  std_logic_vector(9 downto 0);
    dbg_data_o  : out std_logic_vector(15 downto 0);
    lcd_frame_o : out std_logic                       -- one clock after each full LCD rewrite
  );
end entity de2_top;

architecture rtl of de2_top is
  signal rstn     : std_logic;   -- KEY0 synchronised (board_regs), also the power-on reset

  signal io_addr  : std_logic_vector(7 downto 0);
  signal io_data  : std_logic_vector(15 downto 0);
  signal io_cycle : std_logic;
  signal io_write : std_logic;

  signal cs_switches, cs_leds, cs_timer, cs_xio, cs_sevenseg, cs_sevenseg2 : std_logic;
  signal cs_lcd, cs_gled, cs_lcda, cs_sonaren                                : std_logic;
  signal cs_lposlow, cs_lposhigh, cs_lvel, cs_lvelcmd                        : std_logic;
  signal cs_rposlow, cs_rposhigh, cs_rvel, cs_rvelcmd                        : std_logic;
  signal cs_dist                                                             : std_logic_vector(7 downto 0);

  signal timer_count                 : std_logic_vector(15 downto 0);
  signal regs_rdata, robot_rdata     : std_logic_vector(15 downto 0);
  signal regs_rvalid, robot_rvalid   : std_logic;
begin
  rstn_o <= rstn;

  cpu : entity work.scomp
    generic map (MEM_INIT_FILE => MEM_INIT_FILE, WAVE_STATE => WAVE_STATE)
    port map (
      clk_i      => clk_i,
      rstn_i     => rstn,
      io_addr_o  => io_addr,
      io_data_io => io_data,
      io_cycle_o => io_cycle,
      io_write_o => io_write,
      pc_o       => pc_o,
      ac_o       => ac_o,
      ir_o       => ir_o,
      fetch_o    => fetch_o,
      halt_o     => halt_o,
      dbg_addr_i => dbg_addr_i,
      dbg_data_o => dbg_data_o
    );

  -- IO_DATA: the board's one read driver, which is also the bus's weak pull-down: the
  -- word of the device answering an IN, otherwise 'L' (an unanswered IN reads 0, and
  -- SCOMP's OUT drive wins). One process and one driver besides SCOMP's, and only the
  -- bits that change are assigned: GHDL resolves each assigned bit over every driver.
  -- With SIM_EVENT_DRIVEN a 0 in the answer stays 'L', the pull-down's weak 0, which
  -- SCOMP reads as 0 (to_x01): an IN then changes only the bus bits that are 1.
  read_driver : process (regs_rvalid, regs_rdata, robot_rvalid, robot_rdata, cs_timer, io_write, timer_count)
    variable word_v : std_logic_vector(15 downto 0);
    variable bus_v  : std_logic_vector(15 downto 0) := (others => 'U');  -- what is driven ('U': all at start)
  begin
    if regs_rvalid = '1' then
      word_v := regs_rdata;
    elsif robot_rvalid = '1' then
      word_v := robot_rdata;
    elsif cs_timer = '1' and io_write = '0' then
      word_v := timer_count;
    else
      word_v := (others => 'L');
    end if;
    for i in word_v'range loop
      if SIM_EVENT_DRIVEN and word_v(i) = '0' then
        word_v(i) := 'L';
      end if;
      if word_v(i) /= bus_v(i) then
        io_data(i) <= word_v(i);
      end if;
    end loop;
    bus_v := word_v;
  end process read_driver;

  decoder : entity work.io_decoder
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
      cs_lcda_o      => cs_lcda,
      cs_lposlow_o   => cs_lposlow,
      cs_lposhigh_o  => cs_lposhigh,
      cs_lvel_o      => cs_lvel,
      cs_lvelcmd_o   => cs_lvelcmd,
      cs_rposlow_o   => cs_rposlow,
      cs_rposhigh_o  => cs_rposhigh,
      cs_rvel_o      => cs_rvel,
      cs_rvelcmd_o   => cs_rvelcmd,
      cs_dist_o      => cs_dist,
      cs_sonaren_o   => cs_sonaren
    );

  regs : entity work.board_regs
    generic map (SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN)
    port map (
      clk_i         => clk_i,
      rstn_o        => rstn,
      io_write_i    => io_write,
      io_data_i     => io_data,
      cs_switches_i => cs_switches,
      cs_leds_i     => cs_leds,
      cs_xio_i      => cs_xio,
      cs_gled_i     => cs_gled,
      sw_i          => sw_i(15 downto 0),
      key_i         => key_i,
      ledr_o        => ledr_o(15 downto 0),
      ledg_o        => ledg_o(7 downto 0),
      rdata_o       => regs_rdata,
      rvalid_o      => regs_rvalid
    );
  ledr_o(17 downto 16) <= "00";
  ledg_o(8)            <= '0';

  timer_10hz : entity work.timer
    generic map (CLK_HZ => CLK_HZ)
    port map (
      clk_i   => clk_i,
      rstn_i  => rstn,
      clear_i => cs_timer and io_write,
      count_o => timer_count
    );

  sevenseg : entity work.hex_disp4
    generic map (SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN)
    port map (
      clk_i  => clk_i,
      rstn_i => rstn,
      cs_i   => cs_sevenseg and io_write,
      data_i => io_data,
      hex0_o => hex0_o,
      hex1_o => hex1_o,
      hex2_o => hex2_o,
      hex3_o => hex3_o
    );

  sevenseg2 : entity work.hex_disp4
    generic map (SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN)
    port map (
      clk_i  => clk_i,
      rstn_i => rstn,
      cs_i   => cs_sevenseg2 and io_write,
      data_i => io_data,
      hex0_o => hex4_o,
      hex1_o => hex5_o,
      hex2_o => hex6_o,
      hex3_o => hex7_o
    );

  lcd : entity work.slcd
    generic map (CLK_HZ => CLK_HZ, LCD_FAST_SIM => LCD_FAST_SIM)
    port map (
      clk_i      => clk_i,
      rstn_i     => rstn,
      io_write_i => io_write,
      io_data_i  => io_data,
      cs_lcd_i   => cs_lcd,
      cs_lcda_i  => cs_lcda,
      lcd_on_o   => lcd_on_o,
      lcd_rs_o   => lcd_rs_o,
      lcd_rw_o   => lcd_rw_o,
      lcd_en_o   => lcd_en_o,
      lcd_data_o => lcd_data_o,
      frame_o    => lcd_frame_o
    );

  robot : entity work.robot_io
    generic map (SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN)
    port map (
      clk_i         => clk_i,
      rstn_i        => rstn,
      io_write_i    => io_write,
      io_data_i     => io_data,
      cs_lposlow_i  => cs_lposlow,
      cs_lposhigh_i => cs_lposhigh,
      cs_lvel_i     => cs_lvel,
      cs_lvelcmd_i  => cs_lvelcmd,
      cs_rposlow_i  => cs_rposlow,
      cs_rposhigh_i => cs_rposhigh,
      cs_rvel_i     => cs_rvel,
      cs_rvelcmd_i  => cs_rvelcmd,
      cs_dist_i     => cs_dist,
      cs_sonaren_i  => cs_sonaren,
      rdata_o       => robot_rdata,
      rvalid_o      => robot_rvalid,
      dist0_i       => dist0_i,
      dist1_i       => dist1_i,
      dist2_i       => dist2_i,
      dist3_i       => dist3_i,
      dist4_i       => dist4_i,
      dist5_i       => dist5_i,
      dist6_i       => dist6_i,
      dist7_i       => dist7_i,
      lpos_i        => lpos_i,
      rpos_i        => rpos_i,
      lvel_i        => lvel_i,
      rvel_i        => rvel_i,
      lvelcmd_o     => lvelcmd_o,
      rvelcmd_o     => rvelcmd_o,
      sonaren_o     => sonaren_o
    );
end architecture rtl;
