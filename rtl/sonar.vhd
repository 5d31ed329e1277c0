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

  -- The stored readings. A RAM word per sonar (one write port each, at sel) holds its raw
  -- register (0xFFFF at power-up and after a ping without an echo), another its DIST register
  -- (0 at power-up, 0xFFFF after a ping without an echo); the raw and DIST INs read them at
  -- io_addr(2:0). (Two RAMs, not one of both words: each write's data is then used once, and
  -- a netlist builds it only at a store.) The echo flags are a register, and so are the alarm
  -- flags before the SONAREN mask (near_r(i) = echo flag(i) and 17 x raw(i) <= the alarm
  -- distance): set for sel at each store, and for all from keys_lo_r/keys_hi_r (17 x raw of
  -- each sonar's last store, four 16-bit fields to a 64-bit register) at each OUT of the
  -- alarm distance. (A netlist then evaluates the eight compares only under that OUT's
  -- enable, not at every clock as a combinational read of eight stored raws.)
  type reading_mem_t is array (0 to 7) of unsigned(15 downto 0);

  signal raw_mem      : reading_mem_t := (others => x"FFFF");
  signal dist_mem     : reading_mem_t := (others => x"0000");
  signal echo_flags_r : std_logic_vector(7 downto 0) := (others => '0');
  signal near_r       : std_logic_vector(7 downto 0) := (others => '0');
  signal keys_lo_r    : unsigned(63 downto 0) := (others => '0');  -- sonars 0..3
  signal keys_hi_r    : unsigned(63 downto 0) := (others => '0');  -- sonars 4..7
  signal sonaren_r    : std_logic_vector(7 downto 0) := (others => '0');
  signal alarm_r      : unsigned(15 downto 0) := (others => '0');
  signal active_r     : boolean := false;
  signal phase_r      : integer range 0 to PING_END_c := 0;  -- (INIT: phase_r >= INIT_TICK_c)
  signal sel_r        : integer range 0 to 7 := 0;
  signal captured_r   : boolean := false;                     -- this ping's echo is in
  signal pings_r      : integer range 0 to 65535 := 0;

  function key_of(k : natural; lo, hi : unsigned(63 downto 0)) return unsigned is
  begin
    if k < 4 then
      return lo(16 * k + 15 downto 16 * k);
    else
      return hi(16 * (k - 4) + 15 downto 16 * (k - 4));
    end if;
  end function key_of;

  -- what a tick does to the ping: nothing (no sonar enabled), start one (tick 0), count a
  -- tick, count a tick and capture sel's echo
  type ping_step_t is (NONE, START, ADVANCE, CAPTURE);
  -- an OUT that changes a register: none, the alarm distance, SONAREN = 0, another SONAREN
  type sonar_out_t is (NO_OUT, ALARM_OUT, SONAREN_0_OUT, SONAREN_OUT);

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
  -- The registers change only at a 10 kHz tick or an OUT to the sonar: the rest of the
  -- clocks test rstn_i and that (GHDL runs this at every clock and executes only the
  -- statements it reaches; a netlist holds every register under that one condition). Under
  -- it the tick's decision comes first, as a ping_step_t (NONE unless set in the tick's
  -- branch), and the registers follow from it: a netlist then builds the decision only at a
  -- tick (a 2-bit mux on the tick's condition; 1-bit decisions there became ANDs, built at
  -- every clock as terms shared by the registers).
  control : process (clk_i)
    variable step_v    : ping_step_t;            -- what this edge's tick does to the ping
    variable tick_v    : boolean;                -- a tick with a sonar enabled (before this edge)
    variable start_v   : boolean;                -- ... that starts a ping (tick 0)
    variable capture_v : boolean;                -- ... that captures sel's echo
    variable store_v   : boolean;                -- this edge ends or captures sel's ping
    variable echo_v    : std_logic;              -- store_v with an echo
    variable raw_v     : integer range 0 to 511; -- a capture's raw: the tick after the sample - 101
    variable out_v     : sonar_out_t;            -- this edge's OUT to the sonar
    variable wr16_v    : boolean;                -- an OUT of the alarm distance
    variable abort_v   : boolean;                -- an OUT of SONAREN = 0
    variable rawr_v    : unsigned(15 downto 0);  -- sel's raw register after a store
    variable distr_v   : unsigned(15 downto 0);  -- ... and its DIST register
    variable alarm_v   : unsigned(15 downto 0);  -- the alarm distance after this edge
    variable near_v    : std_logic_vector(7 downto 0);
    variable mask_v    : std_logic_vector(7 downto 0);   -- sel, one-hot
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        sonaren_r  <= (others => '0');
        alarm_r    <= (others => '0');
        near_r     <= (others => '0');             -- nothing is within an alarm distance of 0
        active_r   <= false;
        phase_r    <= 0;
        captured_r <= false;
        sel_r      <= 0;
      elsif tick_i = '1' or (cs_i = '1' and io_write_i = '1') then
        -- the 10 kHz controller's decision (uses the SONAREN before this edge)
        step_v := NONE;
        if tick_i = '1' and sonaren_r /= x"00" then
          if not active_r or phase_r = PING_END_c then
            step_v := START;
          elsif phase_r >= LISTEN_FIRST_c and phase_r <= LISTEN_LAST_c
                and echo_i = '1' and not captured_r then
            step_v := CAPTURE;
          else
            step_v := ADVANCE;
          end if;
        end if;
        tick_v    := step_v /= NONE;
        start_v   := step_v = START;
        capture_v := step_v = CAPTURE;
        -- OUTs (after the tick: a write of 0 aborts the ping at this very edge), decided the same way
        out_v := NO_OUT;
        if cs_i = '1' and io_write_i = '1' then
          if io_addr_i = "10000" then
            out_v := ALARM_OUT;
          elsif io_addr_i = "10010" and io_data_i(7 downto 0) = x"00" then
            out_v := SONAREN_0_OUT;
          elsif io_addr_i = "10010" then
            out_v := SONAREN_OUT;
          end if;
        end if;
        wr16_v  := out_v = ALARM_OUT;
        abort_v := out_v = SONAREN_0_OUT;
        if wr16_v then
          alarm_r <= unsigned(io_data_i);
        end if;
        if abort_v or out_v = SONAREN_OUT then
          sonaren_r <= io_data_i(7 downto 0);
        end if;
        -- the ping: a new one at tick 0 on the next enabled sonar, else the next tick
        if start_v then
          sel_r   <= NEXT_c(to_integer(unsigned(std_logic_vector(to_unsigned(sel_r, 3)) & sonaren_r)));
          pings_r <= (pings_r + 1) mod 65536;
        end if;
        if abort_v or start_v then
          active_r   <= not abort_v;
          phase_r    <= 0;
          captured_r <= false;
        elsif tick_v then
          phase_r <= phase_r + 1;
          if capture_v then
            captured_r <= true;
          end if;
        end if;
        -- sel's readings: at a capture, or at a ping's end without an echo
        store_v := capture_v or (start_v and active_r and not captured_r);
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
            -- (one write site each, for the RAMs; 17 x raw also without an echo, unused then)
            echo_v  := '0';
            raw_v   := 0;
            rawr_v  := x"FFFF";
            distr_v := x"FFFF";
            if capture_v then
              echo_v  := '1';
              raw_v   := phase_r - (INIT_TICK_c - 1);
              rawr_v  := to_unsigned(raw_v, 16);
              distr_v := to_unsigned(17 * raw_v - 50, 16);
            end if;
            raw_mem(sel_r)  <= rawr_v;
            dist_mem(sel_r) <= distr_v;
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
            if capture_v and 17 * raw_v <= to_integer(alarm_v) then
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
          rdata_o <= std_logic_vector(raw_mem(i_v));
        else
          rdata_o <= x"FFFF";
        end if;
      elsif io_addr_i(4 downto 3) = "01" then           -- DIST: stale while idle, 0xFFFF if disabled
        if sonaren_r /= x"00" and shift_right(unsigned(sonaren_r), i_v)(0) = '0' then
          rdata_o <= x"FFFF";
        else
          rdata_o <= std_logic_vector(dist_mem(i_v));
        end if;
      elsif io_addr_i = "10000" then                    -- alarm flags
        rdata_o <= x"00" & (near_r and sonaren_r);
      elsif io_addr_i = "10001" then                    -- echo flags
        rdata_o <= x"00" & (echo_flags_r and sonaren_r);
      end if;
    end if;
  end process read_mux;

  sel_o     <= std_logic_vector(to_unsigned(sel_r, 3));
  init_o    <= '1' when phase_r >= INIT_TICK_c else '0';  -- from tick 101 to the ping's end
  sonaren_o <= sonaren_r;
  phase_o   <= std_logic_vector(to_unsigned(phase_r, 9));
  active_o  <= '1' when active_r else '0';
  pings_o   <= std_logic_vector(to_unsigned(pings_r, 16));
end architecture rtl;
