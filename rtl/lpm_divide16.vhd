-- lpm_divide16: a 16-bit signed divider, combinational; a plain numeric_std
-- stand-in for Altera's LPM_DIVIDE (SIGNED, LPM_REMAINDERPOSITIVE = "FALSE").
-- The quotient is truncated toward zero and the remainder has the sign of the
-- dividend. The SCOMP's edge cases are part of the unit:
--   denominator 0      -> quotient 0xFFFF, remainder = the numerator;
--   -32768 / -1        -> quotient 0x8000 (the 16-bit wrap of 32768), remainder 0.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity lpm_divide16 is
  port (
    numer_i    : in  std_logic_vector(15 downto 0);  -- signed dividend
    denom_i    : in  std_logic_vector(15 downto 0);  -- signed divisor
    quotient_o : out std_logic_vector(15 downto 0);  -- signed, truncated toward zero
    remain_o   : out std_logic_vector(15 downto 0)   -- signed, the dividend's sign
  );
end entity lpm_divide16;

architecture rtl of lpm_divide16 is
begin
  divide : process (numer_i, denom_i)
    variable n_v, d_v : signed(15 downto 0);
  begin
    n_v := signed(numer_i);
    d_v := signed(denom_i);
    if d_v = 0 then
      quotient_o <= (others => '1');
      remain_o   <= numer_i;
    elsif n_v = x"8000" and d_v = -1 then
      quotient_o <= x"8000";
      remain_o   <= (others => '0');
    else
      quotient_o <= std_logic_vector(n_v / d_v);
      remain_o   <= std_logic_vector(n_v rem d_v);
    end if;
  end process divide;
end architecture rtl;
