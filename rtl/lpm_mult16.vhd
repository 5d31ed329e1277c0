-- lpm_mult16: a 16 x 16 -> 32-bit signed multiplier, combinational; a plain
-- numeric_std stand-in for Altera's LPM_MULT (LPM_REPRESENTATION = "SIGNED").
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity lpm_mult16 is
  port (
    dataa_i  : in  std_logic_vector(15 downto 0);  -- signed
    datab_i  : in  std_logic_vector(15 downto 0);  -- signed
    result_o : out std_logic_vector(31 downto 0)   -- signed(dataa_i) * signed(datab_i)
  );
end entity lpm_mult16;

-- The product is formed on integers (|a * b| <= 2^30 fits): in synthesis one
-- multiplier (numeric_std's conversions are wires), and in GHDL about twenty
-- times faster than numeric_std's "*" on signed vectors (its bit-serial loop),
-- whose time was most of a MULT instruction's.
architecture rtl of lpm_mult16 is
begin
  multiply : process (dataa_i, datab_i)
    variable a_v, b_v : integer range -2 ** 15 to 2 ** 15 - 1;
    variable p_v      : integer range -2 ** 30 + 2 ** 15 to 2 ** 30;
  begin
    a_v := to_integer(signed(dataa_i));
    b_v := to_integer(signed(datab_i));
    p_v := a_v * b_v;
    result_o <= std_logic_vector(to_signed(p_v, 32));
  end process multiply;
end architecture rtl;
