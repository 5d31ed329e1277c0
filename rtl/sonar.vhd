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
  constant NONE_c         : integer := 65535;

  type word_array_t is array (0 to 7) of integer range 0 to 65535;

  signal raw_r        : word_array_t := (others => NONE_c);  -- stored raw echo times
  signal dist_r       : word_array_t := (others => 0);       -- stored distances (0 at power-up)
  signal echo_flags_r : std_logic_vector(7 downto 0) := (others => '0');
  signal sonaren_r    : std_logic_vector(7 downto 0) := (others => '0');
  signal alarm_r      : integer range 0 to 65535 := 0;
  signal active_r     : boolean := false;
  signal phase_r      : integer range 0 to PING_END_c := 0;
  signal sel_r        : integer range 0 to 7 := 0;
  signal captured_r   : boolean := false;                     -- this ping's echo is in
  signal init_r       : std_logic := '0';
  signal pings_r      : integer range 0 to 65535 := 0;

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
    -- this edge's write into the current transducer's registers (one write site each)
    variable store_v : boolean;
    variable raw_v   : integer range 0 to 65535;
    variable dist_v  : integer range 0 to 65535;
    variable flag_v  : std_logic;
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        sonaren_r  <= (others => '0');
        alarm_r    <= 0;
        active_r   <= false;
        phase_r    <= 0;
        init_r     <= '0';
        captured_r <= false;
        sel_r      <= 0;
      else
        store_v := false;
        -- the 10 kHz controller (uses the SONAREN before this edge)
        if tick_i = '1' and sonaren_r /= x"00" then
          if not active_r or phase_r = PING_END_c then
            if active_r and not captured_r then          -- the ping ends without an echo
              store_v := true;
              raw_v   := NONE_c;
              dist_v  := NONE_c;
              flag_v  := '0';
            end if;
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
              raw_v      := phase_r + 1 - INIT_TICK_c;
              dist_v     := 17 * raw_v - 50;
              flag_v     := '1';
              captured_r <= true;
            end if;
          end if;
        end if;
        if store_v then
          for k in 0 to 7 loop                -- one register per transducer, its own enable
            if sel_r = k then
              raw_r(k)        <= raw_v;
              dist_r(k)       <= dist_v;
              echo_flags_r(k) <= flag_v;
            end if;
          end loop;
        end if;
        -- OUTs (after the tick: a write of 0 aborts the ping at this very edge)
        if cs_i = '1' and io_write_i = '1' then
          case to_integer(unsigned(io_addr_i)) is
            when 16 =>
              alarm_r <= to_integer(unsigned(io_data_i));
            when 18 =>
              sonaren_r <= io_data_i(7 downto 0);
              if io_data_i(7 downto 0) = x"00" then
                active_r   <= false;
                phase_r    <= 0;
                init_r     <= '0';
                captured_r <= false;
              end if;
            when others =>
              null;
          end case;
        end if;
      end if;
    end if;
  end process control;

  read_mux : process (all)
    variable addr_v  : integer range 0 to 31;
    variable i_v     : integer range 0 to 7;
    variable flags_v : std_logic_vector(7 downto 0);
    variable any_v   : boolean;
  begin
    rdata_o <= (others => '0');
    flags_v := (others => '0');
    any_v   := sonaren_r /= x"00";
    if cs_i = '1' and io_write_i = '0' then
      addr_v := to_integer(unsigned(io_addr_i));
      i_v    := addr_v mod 8;
      case addr_v is
        when 0 to 7 =>                                  -- raw: 0xFFFF when idle or disabled
          if any_v and sonaren_r(i_v) = '1' then
            rdata_o <= std_logic_vector(to_unsigned(raw_r(i_v), 16));
          else
            rdata_o <= x"FFFF";
          end if;
        when 8 to 15 =>                                 -- DIST: stale while idle, 0xFFFF if disabled
          if any_v and sonaren_r(i_v) = '0' then
            rdata_o <= x"FFFF";
          else
            rdata_o <= std_logic_vector(to_unsigned(dist_r(i_v), 16));
          end if;
        when 16 =>                                      -- alarm flags
          for k in 0 to 7 loop
            if sonaren_r(k) = '1' and echo_flags_r(k) = '1' and 17 * raw_r(k) <= alarm_r then
              flags_v(k) := '1';
            else
              flags_v(k) := '0';
            end if;
          end loop;
          rdata_o(7 downto 0) <= flags_v;
        when 17 =>                                      -- echo flags
          rdata_o(7 downto 0) <= echo_flags_r and sonaren_r;
        when others =>
          null;
      end case;
    end if;
  end process read_mux;

  sel_o     <= std_logic_vector(to_unsigned(sel_r, 3));
  init_o    <= init_r;
  sonaren_o <= sonaren_r;
  phase_o   <= std_logic_vector(to_unsigned(phase_r, 9));
  active_o  <= '1' when active_r else '0';
  pings_o   <= std_logic_vector(to_unsigned(pings_r, 16));
end architecture rtl;
