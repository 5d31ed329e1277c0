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

architecture rtl of lpm_mult16 is
begin
  result_o <= std_logic_vector(signed(dataa_i) * signed(datab_i));
end architecture rtl;
