-- Simulation only: the sonar receiver's latched echo line from per-transducer echo delays.
-- Synthesizable (no to_01), so GHDL converts it with the board for the Verilator engine
-- (tb/hdl/vl_board_core.vhd): both engines simulate this text.
-- A delay of d ticks after INIT gives the sonar raw = max(d, 9) when d <= 399 (docs/robot-io.md).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity echo_model is
  port (
    clk_i         : in  std_logic;
    tick_i        : in  std_logic;                      -- 10 kHz enable
    sel_i         : in  std_logic_vector(2 downto 0);   -- sonar's sel_o
    init_i        : in  std_logic;                      -- sonar's init_o
    echo0_ticks_i : in  std_logic_vector(15 downto 0);  -- ticks after INIT; x"FFFF" = no echo
    echo1_ticks_i : in  std_logic_vector(15 downto 0);
    echo2_ticks_i : in  std_logic_vector(15 downto 0);
    echo3_ticks_i : in  std_logic_vector(15 downto 0);
    echo4_ticks_i : in  std_logic_vector(15 downto 0);
    echo5_ticks_i : in  std_logic_vector(15 downto 0);
    echo6_ticks_i : in  std_logic_vector(15 downto 0);
    echo7_ticks_i : in  std_logic_vector(15 downto 0);
    echo_o        : out std_logic                       -- latched until INIT falls
  );
end entity echo_model;

architecture sim of echo_model is
  -- ticks with INIT high, before this one, saturating at 65532: there since_init + 2 reaches
  -- 65534, the longest delay with an echo, so the no-echo delay 65535 needs no test of its own
  -- (since_init + 2 >= 65535 never holds) and the compare reads the selected delay once
  constant SINCE_MAX_c : integer := 65532;
  signal since_init : integer range 0 to SINCE_MAX_c := 0;
  signal echo_r     : std_logic := '0';
begin
  model : process (clk_i)
    variable delay_v : integer range 0 to 65535;
  begin
    if rising_edge(clk_i) then
      if tick_i = '1' then
        if init_i = '0' then
          since_init <= 0;
          echo_r     <= '0';
        else
          -- sel's delay by a tree of 2-way choices on sel's bits: each choice used once, so the
          -- converted netlist (Verilator's model) evaluates only the taken side, at a tick with
          -- INIT high, not an 8-way selection at every clock
          if sel_i(2) = '0' then
            if sel_i(1) = '0' then
              if sel_i(0) = '0' then delay_v := to_integer(unsigned(echo0_ticks_i));
              else                   delay_v := to_integer(unsigned(echo1_ticks_i)); end if;
            else
              if sel_i(0) = '0' then delay_v := to_integer(unsigned(echo2_ticks_i));
              else                   delay_v := to_integer(unsigned(echo3_ticks_i)); end if;
            end if;
          else
            if sel_i(1) = '0' then
              if sel_i(0) = '0' then delay_v := to_integer(unsigned(echo4_ticks_i));
              else                   delay_v := to_integer(unsigned(echo5_ticks_i)); end if;
            else
              if sel_i(0) = '0' then delay_v := to_integer(unsigned(echo6_ticks_i));
              else                   delay_v := to_integer(unsigned(echo7_ticks_i)); end if;
            end if;
          end if;
          -- at the end of tick 101 + since_init; the sonar sees the line one tick later
          if since_init + 2 >= delay_v then
            echo_r <= '1';
          end if;
          if since_init < SINCE_MAX_c then
            since_init <= since_init + 1;
          end if;
        end if;
      end if;
    end if;
  end process model;

  echo_o <= echo_r;
end architecture sim;
