-- Bare-GHDL benchmark of the whole board: board_sim (the DE2 board with SCOMP and its
-- VHDL clock) driven by a VHDL stand-in for the AmigoBot, with no Python anywhere.
-- The operator presses KEY3 at 0.5 s and KEY2 at 1.0 s (as the co-simulation does);
-- every 5 ms the stand-in integrates the wheel commands into encoder counts and
-- velocities and serves sonar echoes of a wall 20 cm to the side that slowly
-- oscillates, and a far front wall. `ghdl -r bench_board --stop-time=...` times it.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity bench_board is
  generic (
    CLK_HZ        : positive := 100_000;
    MEM_INIT_FILE : string   := "";
    SWITCHES      : natural  := 16#0020#;
    SIM_EVENT_DRIVEN : boolean := true      -- board_sim's default (false: the clocked devices)
  );
end entity bench_board;

architecture sim of bench_board is
  signal key      : std_logic_vector(3 downto 0) := "1111";
  signal sw       : std_logic_vector(17 downto 0);
  signal dist_side, dist_front : std_logic_vector(15 downto 0) := x"FFFF";
  signal lpos, rpos : std_logic_vector(31 downto 0) := (others => '0');
  signal lvel, rvel : std_logic_vector(15 downto 0) := (others => '0');
  signal lvelcmd, rvelcmd : std_logic_vector(15 downto 0);
begin
  sw <= std_logic_vector(to_unsigned(SWITCHES, 18));

  board : entity work.board_sim
    generic map (CLK_HZ => CLK_HZ, MEM_INIT_FILE => MEM_INIT_FILE, LCD_FAST_SIM => false,
                 SIM_EVENT_DRIVEN => SIM_EVENT_DRIVEN)
    port map (
      key_i => key, sw_i => sw,
      dist0_i => dist_side, dist1_i => dist_side, dist2_i => dist_front, dist3_i => dist_front,
      dist4_i => dist_side, dist5_i => dist_side, dist6_i => x"FFFF", dist7_i => x"FFFF",
      lpos_i => lpos, rpos_i => rpos, lvel_i => lvel, rvel_i => rvel,
      lvelcmd_o => lvelcmd, rvelcmd_o => rvelcmd
    );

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
end architecture sim;
