-- LCD controller (SLCD) for the DE2's HD44780-compatible 16x2 module: initialises it,
-- then keeps rewriting the text: the word of the last OUT as 4 hex digits (LCD, 0x06)
-- or, in ASCII_EN mode (LCDA, 0x08), a 4-letter word for a state code.
-- Runs from a ~10 kHz clock enable divided from CLK_HZ; LCD_FAST_SIM shortens every wait.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity slcd is
  generic (
    CLK_HZ       : positive := 100_000;
    LCD_FAST_SIM : boolean  := false   -- simulation shortcut: a tick every clock, minimal waits
  );
  port (
    clk_i      : in  std_logic;
    rstn_i     : in  std_logic;                      -- synchronous, active low: word 0, hex mode, LCD re-powered
    io_write_i : in  std_logic;                      -- high for OUT
    io_data_i  : in  std_logic_vector(15 downto 0);  -- the bus (OUT data)
    cs_lcd_i   : in  std_logic;                      -- LCD (0x06): hex mode
    cs_lcda_i  : in  std_logic;                      -- LCDA (0x08): ASCII_EN mode
    lcd_on_o   : out std_logic := '0';               -- module power, '0' during reset
    lcd_rs_o   : out std_logic := '0';               -- 0 = command, 1 = data
    lcd_rw_o   : out std_logic;                      -- tied low (write only)
    lcd_en_o   : out std_logic := '0';               -- E: the module latches on its falling edge
    lcd_data_o : out std_logic_vector(7 downto 0) := (others => '0');
    frame_o    : out std_logic := '0'                -- one clock after each full rewrite of both lines
  );
end entity slcd;

architecture rtl of slcd is
  -- the slow clock enable: about 10 kHz (every clock in the simulation shortcut)
  function tick_clocks return positive is
  begin
    if LCD_FAST_SIM then
      return 1;
    end if;
    return maximum(1, CLK_HZ / 10_000);
  end function tick_clocks;

  constant TICK_CLOCKS_c : positive := tick_clocks;
  constant CLOCK_NS_c    : natural  := 1_000_000_000 / CLK_HZ;     -- rounded down: waits come out longer
  constant TICK_NS_c     : positive := maximum(1, TICK_CLOCKS_c * CLOCK_NS_c);

  -- ticks to wait for `ns` (the faithful timing) or 0 in the simulation shortcut
  function wait_ticks(ns : natural) return natural is
  begin
    if LCD_FAST_SIM then
      return 0;
    end if;
    return (ns + TICK_NS_c - 1) / TICK_NS_c;
  end function wait_ticks;

  -- Waits, with margin over the datasheet's minimums (15 ms, 4.1 ms, 100 us, 1.52 ms, 37 us).
  -- A write is SETUP, PULSE (E high), HOLD: one tick each; the extra wait follows HOLD,
  -- so a command has at least 2 ticks (HOLD + next SETUP) before the next E rise.
  constant POWER_ON_TICKS_c : natural := maximum(1, wait_ticks(20_000_000));
  constant TWO_TICKS_NS_c   : natural := 2 * TICK_NS_c;

  function extra_ticks(ns : natural) return natural is
  begin
    if ns <= TWO_TICKS_NS_c then
      return 0;
    end if;
    return wait_ticks(ns - TWO_TICKS_NS_c);
  end function extra_ticks;

  constant WAIT_FSET1_c : natural := extra_ticks(5_000_000);  -- after the 1st function set (>= 4.1 ms)
  constant WAIT_FSET2_c : natural := extra_ticks(200_000);    -- after the 2nd (>= 100 us)
  constant WAIT_CLEAR_c : natural := extra_ticks(2_000_000);  -- clear display (>= 1.52 ms)
  constant WAIT_CMD_c   : natural := extra_ticks(50_000);     -- everything else (>= 37 us)

  constant INIT_STEPS_c  : natural := 8;
  constant FRAME_STEPS_c : natural := 34;  -- set address, 16 characters, set address, 16 characters
  constant LAST_STEP_c   : natural := INIT_STEPS_c + FRAME_STEPS_c - 1;

  type phase_t is (POWER_WAIT, SETUP, PULSE, HOLD, EXTRA_WAIT);

  signal word       : std_logic_vector(15 downto 0) := (others => '0');
  signal ascii_mode : boolean := false;

  subtype char_t is std_logic_vector(7 downto 0);

  -- character codes by table look-up and nibbles by bit tests: numeric_std's
  -- to_unsigned/to_integer cost several hundred instructions a call in GHDL, and the
  -- sequencer converts at every character it writes
  type char_table_t is array (0 to 255) of char_t;
  function char_table return char_table_t is
    variable t_v : char_table_t;
  begin
    for n in t_v'range loop
      t_v(n) := std_logic_vector(to_unsigned(n, 8));
    end loop;
    return t_v;
  end function char_table;
  constant CODES_c : char_table_t := char_table;

  function ascii(c : character) return char_t is
  begin
    return CODES_c(character'pos(c));
  end function ascii;

  -- a nibble's value, a metavalue bit read as 0 (as to_01 does)
  function nibble_value(nibble : std_logic_vector(3 downto 0)) return natural is
    variable n_v : natural range 0 to 15 := 0;
  begin
    if nibble(3) = '1' or nibble(3) = 'H' then n_v := n_v + 8; end if;
    if nibble(2) = '1' or nibble(2) = 'H' then n_v := n_v + 4; end if;
    if nibble(1) = '1' or nibble(1) = 'H' then n_v := n_v + 2; end if;
    if nibble(0) = '1' or nibble(0) = 'H' then n_v := n_v + 1; end if;
    return n_v;
  end function nibble_value;

  function hex_char(nibble : std_logic_vector(3 downto 0)) return char_t is
    variable n_v : natural range 0 to 15;
  begin
    n_v := nibble_value(nibble);
    if n_v < 10 then
      return CODES_c(16#30# + n_v);
    end if;
    return CODES_c(16#41# + n_v - 10);
  end function hex_char;

  constant STATE_WORDS_c : string(1 to 40) :=
    "RDY!" & "KEY2" & "LEFT" & "RGHT" & "FRWD" & "ITRN" & "ADJO" & "ADJI" & "DONE" & "STOP";

  -- the state code of an LCDA word: its value when it is 0..9, else 10 (any other)
  function state_code(w : std_logic_vector(15 downto 0)) return natural is
    variable n_v : natural;
  begin
    for i in 15 downto 4 loop
      if w(i) = '1' or w(i) = 'H' then
        return 10;
      end if;
    end loop;
    n_v := nibble_value(w(3 downto 0));
    if n_v > 9 then
      return 10;
    end if;
    return n_v;
  end function state_code;

  -- character `pos` (0..3) of the 4-character text for `w`
  function text_char(w : std_logic_vector(15 downto 0); ascii_en : boolean; pos : natural) return char_t is
    variable code_v : natural;
  begin
    if not ascii_en then
      return hex_char(w(15 - 4 * pos downto 12 - 4 * pos));
    end if;
    code_v := state_code(w);
    if code_v <= 9 then
      return ascii(STATE_WORDS_c(4 * code_v + pos + 1));
    end if;
    if pos = 0 then
      return ascii('?');
    end if;
    return hex_char(w(15 - 4 * pos downto 12 - 4 * pos));   -- '?' and the low 3 hex digits
  end function text_char;

  -- one LCD write of the program: init commands, then the frame
  procedure step_write(s : natural; w : std_logic_vector(15 downto 0); ascii_en : boolean;
                       rs_v : out std_logic; data_v : out char_t; extra_v : out natural) is
    variable col_v : natural;
  begin
    rs_v    := '0';
    extra_v := WAIT_CMD_c;
    case s is
      when 0      => data_v := x"38"; extra_v := WAIT_FSET1_c;  -- function set: 8 bits, 2 lines, 5x8
      when 1      => data_v := x"38"; extra_v := WAIT_FSET2_c;
      when 2      => data_v := x"38";
      when 3      => data_v := x"38";
      when 4      => data_v := x"08";                           -- display off
      when 5      => data_v := x"01"; extra_v := WAIT_CLEAR_c;  -- clear display
      when 6      => data_v := x"0C";                           -- display on, no cursor, no blink
      when 7      => data_v := x"06";                           -- entry mode: increment, no shift
      when 8      => data_v := x"80";                           -- DDRAM address 0x00 (line 1)
      when 25     => data_v := x"C0";                           -- DDRAM address 0x40 (line 2)
      when others =>
        rs_v := '1';
        if s < 25 then
          col_v := s - 9;
        else
          col_v := 16;                                          -- line 2: spaces
        end if;
        if col_v < 4 then
          data_v := text_char(w, ascii_en, col_v);
        else
          data_v := ascii(' ');
        end if;
    end case;
  end procedure step_write;
begin
  assert CLK_HZ <= 1_000_000_000 report "slcd: CLK_HZ above 1 GHz" severity failure;

  -- The word register, the 10 kHz clock enable and the sequencer in one process; the
  -- counters are variables (they change every clock; signals would cost an event each).
  lcd_sequencer : process (clk_i)
    variable tick_count_v : natural range 0 to TICK_CLOCKS_c - 1 := 0;
    variable phase_v      : phase_t := POWER_WAIT;
    variable step_v       : natural range 0 to LAST_STEP_c := 0;
    variable wait_v       : natural range 0 to 1_000_000 := POWER_ON_TICKS_c;
    variable in_reset_v   : boolean := true;    -- the initial values are the reset values
    variable frame_v      : boolean := false;
    variable rs_v         : std_logic;
    variable data_v       : char_t;
    variable extra_v      : natural;
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        if not in_reset_v then              -- the reset work, once per reset
          in_reset_v   := true;
          word         <= (others => '0');
          ascii_mode   <= false;
          lcd_on_o     <= '0';
          lcd_rs_o     <= '0';
          lcd_en_o     <= '0';
          lcd_data_o   <= (others => '0');
          frame_o      <= '0';
          frame_v      := false;
        end if;
        tick_count_v := 0;
        phase_v      := POWER_WAIT;
        step_v       := 0;
        wait_v       := POWER_ON_TICKS_c;
      else
        if in_reset_v then
          in_reset_v := false;
          lcd_on_o   <= '1';
        end if;
        if io_write_i = '1' and (cs_lcd_i = '1' or cs_lcda_i = '1') then
          word       <= to_01(io_data_i);
          ascii_mode <= cs_lcda_i = '1';
        end if;
        if frame_v then
          frame_v := false;
          frame_o <= '0';
        end if;
        if tick_count_v /= TICK_CLOCKS_c - 1 then
          tick_count_v := tick_count_v + 1;
        else
          tick_count_v := 0;
          case phase_v is
            when POWER_WAIT =>
              if wait_v <= 1 then
                phase_v := SETUP;
              else
                wait_v := wait_v - 1;
              end if;
            when SETUP =>                     -- RS and D settle while E is low
              step_write(step_v, word, ascii_mode, rs_v, data_v, extra_v);
              lcd_rs_o   <= rs_v;
              lcd_data_o <= data_v;
              wait_v     := extra_v;
              phase_v    := PULSE;
            when PULSE =>
              lcd_en_o <= '1';
              phase_v  := HOLD;
            when HOLD =>                      -- E falls: the module latches; RS and D held
              lcd_en_o <= '0';
              if wait_v = 0 then
                phase_v := SETUP;
              else
                phase_v := EXTRA_WAIT;
              end if;
              if step_v = LAST_STEP_c then
                step_v  := INIT_STEPS_c;
                frame_v := true;
                frame_o <= '1';
              else
                step_v := step_v + 1;
              end if;
            when EXTRA_WAIT =>
              if wait_v <= 1 then
                phase_v := SETUP;
              end if;
              if wait_v > 0 then
                wait_v := wait_v - 1;
              end if;
          end case;
        end if;
      end if;
    end if;
  end process lcd_sequencer;

  lcd_rw_o <= '0';
end architecture rtl;
