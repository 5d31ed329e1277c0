-- Bare-GHDL benchmark of the whole board: board_sim (the DE2 board with SCOMP and its
-- VHDL clock) with no Python anywhere. `ghdl -r bench_board --stop-time=...` times it.
-- Its inputs come from one of two sources:
-- * STIMULUS_FILE = "": a VHDL stand-in for the AmigoBot. The operator presses KEY3 at
--   0.5 s and KEY2 at 1.0 s (as the co-simulation does); every 5 ms the stand-in
--   integrates the wheel commands into encoder counts and velocities and serves sonar
--   echoes of a wall 20 cm to the side that slowly oscillates, and a far front wall.
-- * STIMULUS_FILE = a text file (tb/bench.py writes it from a co-simulation run): the
--   board inputs of every plant step of that run, applied at the step's start, so the
--   board does exactly the work it does in the co-simulation, without the Python.
--   The file is read whole at time 0 (tb/bench.py subtracts that start-up).
--   Each line: step index, then KEY3..0, SW17..0, DIST0..DIST7, LPOS and RPOS as high
--   and low 16-bit halves, LVEL, RVEL (decimal; the 16-bit words unsigned); a line is
--   applied at step * STEP_NS and stays until the next one.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;
use std.textio.all;

entity bench_board is
  generic (
    CLK_HZ           : positive := 100_000;
    MEM_INIT_FILE    : string   := "";
    SWITCHES         : natural  := 16#0020#;  -- the stand-in's switches
    STIMULUS_FILE    : string   := "";        -- "" = the stand-in, else a recorded run (see above)
    STEP_NS          : positive := 5_000_000; -- the recorded run's plant step
    SIM_EVENT_DRIVEN : boolean  := true;      -- board_sim's default (false: the clocked devices)
    WAVE_STATE       : boolean  := false      -- as the co-simulation without waves
  );
end entity bench_board;

architecture sim of bench_board is
  signal key        : std_logic_vector(3 downto 0) := "1111";
  signal sw         : std_logic_vector(17 downto 0) := (others => '0');
  signal dist0, dist1, dist2, dist3, dist4, dist5, dist6, dist7 : std_logic_vector(15 downto 0) := x"FFFF";
  signal lpos, rpos : std_logic_vector(31 downto 0) := (others => '0');
  signal lvel, rvel : std_logic_vector(15 downto 0) := (others => '0');
  signal lvelcmd, rvelcmd : std_logic_vector(15 downto 0);
begin
  board : entity work.board_sim
    generic map (CLK_HZ => CLK_HZ, MEM_INIT_FILE => MEM_INIT_FILE, LCD_FAST_SIM => false,
                 SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN, WAVE_STATE => WAVE_STATE)
    port map (
      key_i => key, sw_i => sw,
      dist0_i => dist0, dist1_i => dist1, dist2_i => dist2, dist3_i => dist3,
      dist4_i => dist4, dist5_i => dist5, dist6_i => dist6, dist7_i => dist7,
      lpos_i => lpos, rpos_i => rpos, lvel_i => lvel, rvel_i => rvel,
      lvelcmd_o => lvelcmd, rvelcmd_o => rvelcmd
    );

  stand_in : if STIMULUS_FILE = "" generate
    signal dist_side, dist_front : std_logic_vector(15 downto 0) := x"FFFF";
  begin
    sw <= std_logic_vector(to_unsigned(SWITCHES, 18));
    dist0 <= dist_side;
    dist1 <= dist_side;
    dist2 <= dist_front;
    dist3 <= dist_front;
    dist4 <= dist_side;
    dist5 <= dist_side;

    operator : process
    begin
      wait for 500 ms;  key(3) <= '0';
      wait for 200 ms;  key(3) <= '1';
      wait for 300 ms;  key(2) <= '0';
      wait for 200 ms;  key(2) <= '1';
      wait;
    end process operator;

    -- 500 mm/s per 127 command units, 39000 counts per 314.16 mm: 2.4437 counts per unit per 5 ms
    plant_stand_in : process
      variable l_v, r_v : integer := 0;
      variable t_v : natural := 0;
      variable side_v : integer;
    begin
      wait for 5 ms;
      t_v := t_v + 1;
      l_v := l_v + (to_integer(signed(lvelcmd)) * 24437) / 10000;
      r_v := r_v - (to_integer(signed(rvelcmd)) * 24437) / 10000;
      lpos <= std_logic_vector(to_signed(l_v, 32));
      rpos <= std_logic_vector(to_signed(r_v, 32));
      lvel <= lvelcmd;
      rvel <= rvelcmd;
      if t_v mod 8 = 0 then  -- a ping ends every 40 ms
        side_v := 200 + ((t_v / 8) mod 40) - 20;
        dist_side  <= std_logic_vector(to_unsigned(side_v, 16));
        dist_front <= std_logic_vector(to_unsigned(1500, 16));
      end if;
    end process plant_stand_in;
  end generate stand_in;

  recorded : if STIMULUS_FILE /= "" generate
    replay : process
      constant FIELDS_c : natural := 17;   -- step, KEY, SW, DIST0..7, LPOS hi lo, RPOS hi lo, LVEL, RVEL
      type row_t is array (0 to FIELDS_c - 1) of natural;
      type rows_t is array (natural range <>) of row_t;
      type rows_ptr_t is access rows_t;
      file stimulus : text;
      variable status_v : file_open_status;
      variable l_v      : line;
      variable rows_v   : rows_ptr_t;
      variable n_v      : natural := 0;
      variable row_v    : row_t;
      variable x_v      : integer;
      variable good_v   : boolean;

      function word(v : natural) return std_logic_vector is
      begin
        return std_logic_vector(to_unsigned(v, 16));
      end function word;
    begin
      -- read the whole file first (at time 0), so the replay itself costs next to nothing
      for reading in 1 to 2 loop
        file_open(status_v, stimulus, STIMULUS_FILE, read_mode);
        assert status_v = open_ok report "bench_board: cannot open " & STIMULUS_FILE severity failure;
        n_v := 0;
        while not endfile(stimulus) loop
          readline(stimulus, l_v);
          next when l_v'length = 0;
          if reading = 2 then
            for f in row_t'range loop
              read(l_v, x_v, good_v);
              assert good_v and x_v >= 0
                report "bench_board: " & STIMULUS_FILE & ": line " & integer'image(n_v + 1) & ": bad field"
                severity failure;
              rows_v(n_v)(f) := x_v;
            end loop;
          end if;
          n_v := n_v + 1;
        end loop;
        file_close(stimulus);
        if reading = 1 then
          rows_v := new rows_t(0 to n_v - 1);
        end if;
      end loop;
      for r in 0 to n_v - 1 loop
        row_v := rows_v(r);
        if row_v(0) * (STEP_NS * 1 ns) > now then
          wait for row_v(0) * (STEP_NS * 1 ns) - now;
        end if;
        key   <= std_logic_vector(to_unsigned(row_v(1), 4));
        sw    <= std_logic_vector(to_unsigned(row_v(2), 18));
        dist0 <= word(row_v(3));
        dist1 <= word(row_v(4));
        dist2 <= word(row_v(5));
        dist3 <= word(row_v(6));
        dist4 <= word(row_v(7));
        dist5 <= word(row_v(8));
        dist6 <= word(row_v(9));
        dist7 <= word(row_v(10));
        lpos  <= word(row_v(11)) & word(row_v(12));
        rpos  <= word(row_v(13)) & word(row_v(14));
        lvel  <= word(row_v(15));
        rvel  <= word(row_v(16));
      end loop;
      deallocate(rows_v);
      wait;
    end process replay;
  end generate recorded;
end architecture sim;
