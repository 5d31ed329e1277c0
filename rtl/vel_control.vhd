-- One AmigoBot wheel's velocity controller of the 2011 DE2bot: PI + feed-forward at each
-- rising edge of the 10 Hz clock, with the 2011 clamps; PWM duty and direction out (docs/robot-io.md).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity vel_control is
  generic (
    NEGATE_CMD : boolean := false                   -- true for the right wheel
  );
  port (
    clk_i       : in  std_logic;
    rstn_i      : in  std_logic;                     -- synchronous, active low (KEY0)
    rise_10hz_i : in  std_logic;                     -- one clock at each rising edge of 10 Hz
    velcmd_i    : in  std_logic_vector(15 downto 0); -- the latched command word (low byte counts)
    count_i     : in  std_logic_vector(31 downto 0); -- the raw encoder count now
    prev_i      : in  std_logic_vector(31 downto 0); -- the count at the last 10 Hz edge: the window's V = count - prev
    duty_o      : out std_logic_vector(11 downto 0); -- |drive|
    dir_o       : out std_logic;                     -- '1' = negative drive
    drive_o     : out std_logic_vector(12 downto 0)  -- the signed drive (-4095..4095)
  );
end entity vel_control;

architecture rtl of vel_control is
  constant DRIVE_MAX_c : integer := 4095;
  constant INTEG_MAX_c : integer := 1024;

  subtype integral_t is integer range -32768 to 32767;

  signal integral_r : integral_t := 0;
  signal drive_r    : integer range -DRIVE_MAX_c to DRIVE_MAX_c := 0;

  -- x as a 16-bit two's complement value (wraps)
  function wrap16(x : integer) return integer is
    variable v_v : std_logic_vector(19 downto 0);
  begin
    v_v := std_logic_vector(to_signed(x, 20));
    return to_integer(signed(v_v(15 downto 0)));
  end function wrap16;

  -- The controller's terms, each a function of the ports and the integral register alone
  -- and called again wherever its value is used: no variable holds a term, each function
  -- returns once (GHDL's netlist of an early return shares its test between two muxes),
  -- and the integral passes as its own 16-bit subtype (an integer parameter is one
  -- sign-extended net for every call inside). Why: a net used twice is evaluated by the
  -- Verilator engine at every board clock; with each term used once, each register's next
  -- value is one expression, evaluated only in the 10 Hz edge's clock (as long as Verilator
  -- substitutes it whole: --gate-stmts in tb/simulators/verilator.py). GHDL runs the
  -- functions only in that clock too.

  -- the command: the low byte, signed; 0x80 is taken as 0; the right wheel's negated
  function cmd_of(velcmd : std_logic_vector(15 downto 0)) return integer is
    variable cmd_v : integer;
  begin
    if velcmd(7 downto 0) = x"80" then
      cmd_v := 0;
    elsif NEGATE_CMD then
      cmd_v := -to_integer(signed(velcmd(7 downto 0)));
    else
      cmd_v := to_integer(signed(velcmd(7 downto 0)));
    end if;
    return cmd_v;
  end function cmd_of;

  -- V/64 as 12-bit signed: bits 17..6 of the window's 32-bit difference (the low 12 bits
  -- of robot_io's LVEL/RVEL word, floor(V/64))
  function vel_of(count, prev : std_logic_vector(31 downto 0)) return integer is
    variable v_v : unsigned(31 downto 0);
  begin
    v_v := unsigned(count) - unsigned(prev);
    return to_integer(signed(v_v(17 downto 6)));
  end function vel_of;

  function err_of(velcmd : std_logic_vector(15 downto 0); count, prev : std_logic_vector(31 downto 0))
    return integer is
  begin
    return cmd_of(velcmd) - vel_of(count, prev);
  end function err_of;

  -- the integral plus this window's error, as 16 bits
  function sum_of(integral : integral_t; velcmd : std_logic_vector(15 downto 0);
                  count, prev : std_logic_vector(31 downto 0)) return integer is
  begin
    return wrap16(integral + err_of(velcmd, count, prev));
  end function sum_of;

  -- the integral's next value
  function integ_of(integral : integral_t; velcmd : std_logic_vector(15 downto 0);
                    count, prev : std_logic_vector(31 downto 0)) return integer is
    variable integ_v : integer;
  begin
    if sum_of(integral, velcmd, count, prev) > INTEG_MAX_c then
      integ_v := INTEG_MAX_c;
    elsif err_of(velcmd, count, prev) < -INTEG_MAX_c then        -- the 2011 test (err, not the sum)
      integ_v := -INTEG_MAX_c;
    else
      integ_v := sum_of(integral, velcmd, count, prev);
    end if;
    return integ_v;
  end function integ_of;

  -- 16 cmd + 9 err + 3 x the next integral (as 16 bits), before the clamp
  function pid_of(integral : integral_t; velcmd : std_logic_vector(15 downto 0);
                  count, prev : std_logic_vector(31 downto 0)) return integer is
  begin
    return 16 * cmd_of(velcmd) + 9 * err_of(velcmd, count, prev)
           + wrap16(3 * integ_of(integral, velcmd, count, prev));
  end function pid_of;

  -- the drive's next value
  function drive_of(integral : integral_t; velcmd : std_logic_vector(15 downto 0);
                    count, prev : std_logic_vector(31 downto 0)) return integer is
    variable drive_v : integer;
  begin
    if pid_of(integral, velcmd, count, prev) > DRIVE_MAX_c then
      drive_v := DRIVE_MAX_c;
    elsif pid_of(integral, velcmd, count, prev) < -DRIVE_MAX_c then
      drive_v := -DRIVE_MAX_c;
    else
      drive_v := pid_of(integral, velcmd, count, prev);
    end if;
    return drive_v;
  end function drive_of;
begin
  control : process (clk_i)
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        integral_r <= 0;
        drive_r    <= 0;
      elsif rise_10hz_i = '1' then
        integral_r <= integ_of(integral_r, velcmd_i, count_i, prev_i);
        drive_r    <= drive_of(integral_r, velcmd_i, count_i, prev_i);
      end if;
    end if;
  end process control;

  duty_o  <= std_logic_vector(to_unsigned(drive_r, 12)) when drive_r >= 0 else
             std_logic_vector(to_unsigned(-drive_r, 12));
  dir_o   <= '1' when drive_r < 0 else '0';
  drive_o <= std_logic_vector(to_signed(drive_r, 13));
end architecture rtl;
