-- The AmigoBot sonar controller of the 2011 DE2bot (IO 0xA0..0xB7): ping sequencing over the
-- enabled transducers on the 10 kHz tick, echo timing, raw/distance registers, alarm, SONAREN.
-- Tick-level behaviour: docs/robot-io.md.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity sonar is
  port (
    clk_i      : in  std_logic;
    rstn_i     : in  std_logic;                      -- synchronous, active low (KEY0)
    tick_i     : in  std_logic;                      -- 10 kHz enable (one clock)
    cs_i       : in  std_logic;                      -- io_cycle and io_addr in 0xA0..0xB7
    io_addr_i  : in  std_logic_vector(4 downto 0);   -- io_addr(4:0)
    io_write_i : in  std_logic;
    io_data_i  : in  std_logic_vector(15 downto 0);
    rdata_o    : out std_logic_vector(15 downto 0);  -- x"0000" unless answering an IN
    sel_o      : out std_logic_vector(2 downto 0);   -- the transducer of the current (or last) ping
    init_o     : out std_logic;                      -- high from INIT (tick 101) to the ping's end
    echo_i     : in  std_logic;                      -- the receiver's latched echo line
    sonaren_o  : out std_logic_vector(7 downto 0);
    phase_o    : out std_logic_vector(8 downto 0);   -- tick within the current ping, 0..501
    active_o   : out std_logic;                      -- a ping is in progress
    pings_o    : out std_logic_vector(15 downto 0)   -- pings started (wraps)
  );
end entity sonar;

architecture rtl of sonar is
  constant PING_END_c     : integer := 501;  -- the last tick of a ping
  constant INIT_TICK_c    : integer := 101;  -- the transducer fires; the echo timer starts
  constant LISTEN_FIRST_c : integer := 109;  -- echo_i counts at the ends of ticks 109..499
  constant LISTEN_LAST_c  : integer := 499;  -- (raw = the tick after the sample - 101 = 9..399)

  -- The stored readings. A RAM word per sonar (one write port, at sel) holds its raw
  -- register (0xFFFF at power-up and after a ping without an echo) and its DIST register
  -- (0 at power-up, 0xFFFF after a ping without an echo); the raw and DIST INs read it at
  -- io_addr(2:0). The echo flags are a register, and so are the alarm flags before the
  -- SONAREN mask (near_r(i) = echo flag(i) and 17 x raw(i) <= the alarm distance): set
  -- for sel at each store, and for all from keys_lo_r/keys_hi_r (17 x raw of each sonar's
  -- last store, four 16-bit fields to a 64-bit register) at each OUT of the alarm
  -- distance. (A netlist then evaluates the eight compares only under that OUT's enable,
  -- not at every clock as a combinational read of eight stored raws.)
  subtype word_t is unsigned(31 downto 0);           -- raw 31..16, DIST 15..0
  type reading_mem_t is array (0 to 7) of word_t;

  signal reading_mem  : reading_mem_t := (others => x"FFFF" & x"0000");
  signal echo_flags_r : std_logic_vector(7 downto 0) := (others => '0');
  signal near_r       : std_logic_vector(7 downto 0) := (others => '0');
  signal keys_lo_r    : unsigned(63 downto 0) := (others => '0');  -- sonars 0..3
  signal keys_hi_r    : unsigned(63 downto 0) := (others => '0');  -- sonars 4..7
  signal sonaren_r    : std_logic_vector(7 downto 0) := (others => '0');
  signal alarm_r      : unsigned(15 downto 0) := (others => '0');
  signal active_r     : boolean := false;
  signal phase_r      : integer range 0 to PING_END_c := 0;
  signal sel_r        : integer range 0 to 7 := 0;
  signal captured_r   : boolean := false;                     -- this ping's echo is in
  signal init_r       : std_logic := '0';
  signal pings_r      : integer range 0 to 65535 := 0;

  function key_of(k : natural; lo, hi : unsigned(63 downto 0)) return unsigned is
  begin
    if k < 4 then
      return lo(16 * k + 15 downto 16 * k);
    else
      return hi(16 * (k - 4) + 15 downto 16 * (k - 4));
    end if;
  end function key_of;

  -- the next enabled transducer after cur (ascending, wrapping; cur itself when it is the
  -- only one), as a table indexed by cur & mask: a ROM in synthesis, no search at run time
  type next_table_t is array (0 to 8 * 256 - 1) of integer range 0 to 7;

  function next_table return next_table_t is
    variable t_v : next_table_t;
    variable idx_v : integer range 0 to 7;
  begin
    for cur in 0 to 7 loop
      for mask in 0 to 255 loop
        t_v(256 * cur + mask) := cur;
        for k in 7 downto 0 loop              -- the nearest after cur wins: search from the far end
          idx_v := (cur + 1 + k) mod 8;
          if (mask / 2 ** idx_v) mod 2 = 1 then
            t_v(256 * cur + mask) := idx_v;
          end if;
        end loop;
      end loop;
    end loop;
    return t_v;
  end function next_table;

  constant NEXT_c : next_table_t := next_table;
begin
  control : process (clk_i)
    variable store_v : boolean;                -- this edge ends or captures sel's ping
    variable echo_v  : std_logic;              -- ... with an echo
    variable raw_v   : integer range 0 to 511; -- a capture's raw: the tick after the sample - 101
    variable word_v  : word_t;
    variable wr16_v  : boolean;                -- an OUT of the alarm distance
    variable alarm_v : unsigned(15 downto 0);  -- the alarm distance after this edge
    variable near_v  : std_logic_vector(7 downto 0);
    variable mask_v  : std_logic_vector(7 downto 0);   -- sel, one-hot
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        sonaren_r  <= (others => '0');
        alarm_r    <= (others => '0');
        near_r     <= (others => '0');             -- nothing is within an alarm distance of 0
        active_r   <= false;
        phase_r    <= 0;
        init_r     <= '0';
        captured_r <= false;
        sel_r      <= 0;
      else
        -- (integers, and vectors only where they are used: GHDL runs this at every clock,
        -- and executes only the statements it reaches)
        store_v := false;
        echo_v  := '0';
        raw_v   := 0;
        wr16_v  := false;
        -- the 10 kHz controller (uses the SONAREN before this edge)
        if tick_i = '1' and sonaren_r /= x"00" then
          if not active_r or phase_r = PING_END_c then
            store_v    := active_r and not captured_r;  -- the ping ends without an echo
            sel_r      <= NEXT_c(to_integer(unsigned(std_logic_vector(to_unsigned(sel_r, 3)) & sonaren_r)));  -- a new ping: tick 0
            active_r   <= true;
            phase_r    <= 0;
            init_r     <= '0';
            captured_r <= false;
            pings_r    <= (pings_r + 1) mod 65536;
          else
            phase_r <= phase_r + 1;
            if phase_r + 1 = INIT_TICK_c then
              init_r <= '1';
            end if;
            if phase_r >= LISTEN_FIRST_c and phase_r <= LISTEN_LAST_c and echo_i = '1' and not captured_r then
              store_v    := true;
              echo_v     := '1';
              raw_v      := phase_r - (INIT_TICK_c - 1);
              captured_r <= true;
            end if;
          end if;
        end if;
        -- OUTs (after the tick: a write of 0 aborts the ping at this very edge)
        if cs_i = '1' and io_write_i = '1' then
          wr16_v := io_addr_i = "10000";
          if wr16_v then
            alarm_r <= unsigned(io_data_i);
          end if;
          if io_addr_i = "10010" then
            sonaren_r <= io_data_i(7 downto 0);
            if io_data_i(7 downto 0) = x"00" then
              active_r   <= false;
              phase_r    <= 0;
              init_r     <= '0';
              captured_r <= false;
            end if;
          end if;
        end if;
        if store_v or wr16_v then
          if wr16_v then                            -- the alarm distance after this edge
            alarm_v := unsigned(io_data_i);
          else
            alarm_v := alarm_r;
          end if;
          -- the alarm flags: at an OUT of the alarm distance each from its stored 17 x raw,
          -- then sel's from its new reading
          near_v := near_r;
          if wr16_v then
            for k in 0 to 7 loop
              if echo_flags_r(k) = '1' and key_of(k, keys_lo_r, keys_hi_r) <= alarm_v then
                near_v(k) := '1';
              else
                near_v(k) := '0';
              end if;
            end loop;
          end if;
          if store_v then
            -- sel's readings (one write site each; 17 x raw also without an echo, unused then)
            if echo_v = '1' then
              word_v := to_unsigned(raw_v, 16) & to_unsigned(17 * raw_v - 50, 16);
            else
              word_v := x"FFFF" & x"FFFF";
            end if;
            reading_mem(sel_r) <= word_v;
            for k in 0 to 7 loop
              if sel_r = k then
                echo_flags_r(k) <= echo_v;
              end if;
            end loop;
            for k in 0 to 3 loop
              if sel_r = k then
                keys_lo_r(16 * k + 15 downto 16 * k) <= to_unsigned(17 * raw_v, 16);
              end if;
              if sel_r = k + 4 then
                keys_hi_r(16 * k + 15 downto 16 * k) <= to_unsigned(17 * raw_v, 16);
              end if;
            end loop;
            mask_v := std_logic_vector(shift_left(to_unsigned(1, 8), sel_r));
            if echo_v = '1' and 17 * raw_v <= to_integer(alarm_v) then
              near_v := near_v or mask_v;
            else
              near_v := near_v and not mask_v;
            end if;
          end if;
          near_r <= near_v;
        end if;
      end if;
    end if;
  end process control;

  read_mux : process (all)
    variable i_v : integer range 0 to 7;
  begin
    rdata_o <= (others => '0');
    i_v     := to_integer(unsigned(io_addr_i(2 downto 0)));
    if cs_i = '1' and io_write_i = '0' then
      if io_addr_i(4 downto 3) = "00" then              -- raw: 0xFFFF when idle or disabled
        if shift_right(unsigned(sonaren_r), i_v)(0) = '1' then
          rdata_o <= std_logic_vector(reading_mem(i_v)(31 downto 16));
        else
          rdata_o <= x"FFFF";
        end if;
      elsif io_addr_i(4 downto 3) = "01" then           -- DIST: stale while idle, 0xFFFF if disabled
        if sonaren_r /= x"00" and shift_right(unsigned(sonaren_r), i_v)(0) = '0' then
          rdata_o <= x"FFFF";
        else
          rdata_o <= std_logic_vector(reading_mem(i_v)(15 downto 0));
        end if;
      elsif io_addr_i = "10000" then                    -- alarm flags
        rdata_o <= x"00" & (near_r and sonaren_r);
      elsif io_addr_i = "10001" then                    -- echo flags
        rdata_o <= x"00" & (echo_flags_r and sonaren_r);
      end if;
    end if;
  end process read_mux;

  sel_o     <= std_logic_vector(to_unsigned(sel_r, 3));
  init_o    <= init_r;
  sonaren_o <= sonaren_r;
  phase_o   <= std_logic_vector(to_unsigned(phase_r, 9));
  active_o  <= '1' when active_r else '0';
  pings_o   <= std_logic_vector(to_unsigned(pings_r, 16));
end architecture rtl;
