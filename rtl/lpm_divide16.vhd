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

-- Computed on integers (VHDL's "/" truncates toward zero and "rem" takes the
-- dividend's sign, as LPM_DIVIDE), converted through unsigned: the same
-- divider in synthesis, and in GHDL many times faster than numeric_std's
-- division of signed vectors.
architecture rtl of lpm_divide16 is
begin
  divide : process (numer_i, denom_i)
    variable n_v, d_v : integer range -2 ** 15 to 2 ** 15 - 1;
  begin
    n_v := to_integer(unsigned(numer_i(14 downto 0)));
    if numer_i(15) = '1' then
      n_v := n_v - 2 ** 15;
    end if;
    d_v := to_integer(unsigned(denom_i(14 downto 0)));
    if denom_i(15) = '1' then
      d_v := d_v - 2 ** 15;
    end if;
    if d_v = 0 then
      quotient_o <= (others => '1');
      remain_o   <= numer_i;
    elsif n_v = -2 ** 15 and d_v = -1 then     -- 32768 does not fit: wraps to 0x8000
      quotient_o <= x"8000";
      remain_o   <= (others => '0');
    else
      quotient_o <= std_logic_vector(to_unsigned((n_v / d_v) mod 2 ** 16, 16));
      remain_o   <= std_logic_vector(to_unsigned((n_v rem d_v) mod 2 ** 16, 16));
    end if;
  end process divide;
end architecture rtl;
