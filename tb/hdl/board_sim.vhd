-- Simulation wrapper of the DE2 board (de2_top): a clock generated in VHDL (period
-- 1 sec / CLK_HZ, so no Python runs per clock), the behavioural HD44780 with the two
-- LCD lines as ports, and the counters `scomp run` needs. Python touches plain ports only.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity board_sim is
  generic (
    CLK_HZ        : positive := 100_000;
    MEM_INIT_FILE : string   := "";
    LCD_FAST_SIM  : boolean  := false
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
    dist0_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist1_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist2_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist3_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist4_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist5_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist6_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    dist7_i          : in  std_logic_vector(15 downto 0) := x"FFFF";
    lpos_i           : in  std_logic_vector(31 downto 0) := (others => '0');
    rpos_i           : in  std_logic_vector(31 downto 0) := (others => '0');
    lvel_i           : in  std_logic_vector(15 downto 0) := (others => '0');
    rvel_i           : in  std_logic_vector(15 downto 0) := (others => '0');
    lvelcmd_o        : out std_logic_vector(15 downto 0);
    rvelcmd_o        : out std_logic_vector(15 downto 0);
    sonaren_o        : out std_logic_vector(7 downto 0);
    -- CPU observation
    rstn_o           : out std_logic;
    pc_o             : out std_logic_vector(9 downto 0);
    ac_o             : out std_logic_vector(15 downto 0);
    ir_o             : out std_logic_vector(15 downto 0);
    fetch_o          : out std_logic;
    halt_o           : out std_logic;
    dbg_addr_i       : in  std_logic_vector(9 downto 0) := (others => '0');
    dbg_data_o       : out std_logic_vector(15 downto 0);
    -- what the LCD shows (HD44780 model), character 0 in bits 127..120
    lcd_line1_o      : out std_logic_vector(127 downto 0);
    lcd_line2_o      : out std_logic_vector(127 downto 0);
    lcd_frames_o     : out std_logic_vector(15 downto 0);   -- full LCD rewrites so far (wraps)
    lcd_writes_o     : out std_logic_vector(31 downto 0);   -- LCD bus writes since power-on
    lcd_violations_o : out std_logic_vector(15 downto 0);   -- LCD timing violations (not with LCD_FAST_SIM)
    -- run control and counters (cycles from the first FETCH after reset, frozen once halt_o is set)
    cycles_o         : out std_logic_vector(31 downto 0);
    instructions_o   : out std_logic_vector(31 downto 0);
    stop_en_i        : in  std_logic := '0';                -- '1': stop the clock at ...
    stop_cycles_i    : in  std_logic_vector(31 downto 0) := (others => '0');  -- ... the first FETCH at or past this cycle
    stopped_o        : out std_logic;                       -- the clock is stopped there
    done_o           : out std_logic                        -- halt_o or stopped_o
  );
end entity board_sim;

architecture sim of board_sim is
  constant PERIOD_c : time := 1 sec / CLK_HZ;
  constant HIGH_c   : time := PERIOD_c / 2;
  constant LOW_c    : time := PERIOD_c - HIGH_c;

  signal clk         : std_logic := '0';
  signal rstn, fetch, halt, stopped : std_logic;
  signal lcd_on, lcd_rs, lcd_rw, lcd_en, lcd_frame : std_logic;
  signal lcd_data    : std_logic_vector(7 downto 0);
  signal cycles_lo, cycles_hi : natural range 0 to 65535 := 0;
  signal instr_lo, instr_hi   : natural range 0 to 65535 := 0;
  signal frames      : natural range 0 to 65535 := 0;
begin
  board : entity work.de2_top
    generic map (CLK_HZ => CLK_HZ, MEM_INIT_FILE => MEM_INIT_FILE, LCD_FAST_SIM => LCD_FAST_SIM)
    port map (
      clk_i => clk, key_i => key_i, sw_i => sw_i, ledr_o => ledr_o, ledg_o => ledg_o,
      hex0_o => hex0_o, hex1_o => hex1_o, hex2_o => hex2_o, hex3_o => hex3_o,
      hex4_o => hex4_o, hex5_o => hex5_o, hex6_o => hex6_o, hex7_o => hex7_o,
      lcd_on_o => lcd_on, lcd_rs_o => lcd_rs, lcd_rw_o => lcd_rw, lcd_en_o => lcd_en,
      lcd_data_o => lcd_data,
      dist0_i => dist0_i, dist1_i => dist1_i, dist2_i => dist2_i, dist3_i => dist3_i,
      dist4_i => dist4_i, dist5_i => dist5_i, dist6_i => dist6_i, dist7_i => dist7_i,
      lpos_i => lpos_i, rpos_i => rpos_i, lvel_i => lvel_i, rvel_i => rvel_i,
      lvelcmd_o => lvelcmd_o, rvelcmd_o => rvelcmd_o, sonaren_o => sonaren_o,
      rstn_o => rstn, pc_o => pc_o, ac_o => ac_o, ir_o => ir_o, fetch_o => fetch, halt_o => halt,
      dbg_addr_i => dbg_addr_i, dbg_data_o => dbg_data_o, lcd_frame_o => lcd_frame
    );

  lcd_module : entity work.hd44780_model
    generic map (CHECK_TIMING => not LCD_FAST_SIM)
    port map (
      lcd_on_i => lcd_on, lcd_rs_i => lcd_rs, lcd_rw_i => lcd_rw, lcd_en_i => lcd_en,
      lcd_data_i => lcd_data, line1_o => lcd_line1_o, line2_o => lcd_line2_o,
      writes_o => lcd_writes_o, violations_o => lcd_violations_o
    );

  lcd_on_o   <= lcd_on;
  lcd_rs_o   <= lcd_rs;
  lcd_rw_o   <= lcd_rw;
  lcd_en_o   <= lcd_en;
  lcd_data_o <= lcd_data;
  rstn_o     <= rstn;
  fetch_o    <= fetch;
  halt_o     <= halt;

  -- The clock. Before each rising edge it checks the stop request: with stop_en_i
  -- it holds the clock low at the first FETCH whose cycle number reaches stop_cycles_i.
  clock_gen : process
    variable limit_hi_v, limit_lo_v : natural range 0 to 65535;
    variable stop_v : boolean;
  begin
    stopped <= '0';
    loop
      wait for LOW_c;
      stop_v := false;
      if stop_en_i = '1' and fetch = '1' and rstn = '1' and halt = '0' then
        limit_hi_v := to_integer(unsigned(to_01(stop_cycles_i(31 downto 16))));
        limit_lo_v := to_integer(unsigned(to_01(stop_cycles_i(15 downto 0))));
        stop_v := cycles_hi > limit_hi_v or (cycles_hi = limit_hi_v and cycles_lo >= limit_lo_v);
      end if;
      if stop_v then
        stopped <= '1';
      else
        stopped <= '0';
        clk     <= '1';
      end if;
      wait for HIGH_c;
      clk <= '0';
    end loop;
  end process clock_gen;
  stopped_o <= stopped;
  done_o    <= halt or stopped;

  -- clocks and instructions from the first FETCH after reset until halt_o is set
  run_counters : process (clk)
    variable running_v : boolean := false;
  begin
    if rising_edge(clk) then
      if rstn /= '1' then
        running_v := false;
        if cycles_lo /= 0 or cycles_hi /= 0 then
          cycles_lo <= 0;
          cycles_hi <= 0;
        end if;
        if instr_lo /= 0 or instr_hi /= 0 then
          instr_lo <= 0;
          instr_hi <= 0;
        end if;
      elsif halt = '0' and (running_v or fetch = '1') then
        running_v := true;
        if cycles_lo = 65535 then
          cycles_lo <= 0;
          cycles_hi <= (cycles_hi + 1) mod 65536;
        else
          cycles_lo <= cycles_lo + 1;
        end if;
        if fetch = '1' then
          if instr_lo = 65535 then
            instr_lo <= 0;
            instr_hi <= (instr_hi + 1) mod 65536;
          else
            instr_lo <= instr_lo + 1;
          end if;
        end if;
      end if;
    end if;
  end process run_counters;
  cycles_o       <= std_logic_vector(to_unsigned(cycles_hi, 16)) & std_logic_vector(to_unsigned(cycles_lo, 16));
  instructions_o <= std_logic_vector(to_unsigned(instr_hi, 16)) & std_logic_vector(to_unsigned(instr_lo, 16));

  lcd_frame_counter : process (clk)
  begin
    if rising_edge(clk) then
      if lcd_frame = '1' then
        frames <= (frames + 1) mod 65536;
      end if;
    end if;
  end process lcd_frame_counter;
  lcd_frames_o <= std_logic_vector(to_unsigned(frames, 16));
end architecture sim;
