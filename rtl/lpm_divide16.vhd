-- lpm_divide16: a 16-bit signed divider, combinational; a plain numeric_std
-- stand-in for Altera's LPM_DIVIDE (SIGNED, LPM_REMAINDERPOSITIVE = "TRUE", the
-- default): for d /= 0, n = q*d + r with 0 <= r < |d| (-7/2 = -4 r 1).
-- The SCOMP's edge cases are part of the unit:
--   denominator 0      -> quotient 0xFFFF, remainder = the numerator;
--   -32768 / -1        -> quotient 0x8000 (the 16-bit wrap of 32768), remainder 0.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity lpm_divide16 is
  port (
    numer_i    : in  std_logic_vector(15 downto 0);  -- signed dividend
    denom_i    : in  std_logic_vector(15 downto 0);  -- signed divisor
    quotient_o : out std_logic_vector(15 downto 0);  -- signed: floor(n/d) for d > 0, ceil(n/d) for d < 0
    remain_o   : out std_logic_vector(15 downto 0)   -- 0 .. |d| - 1 (never negative)
  );
end entity lpm_divide16;

-- Computed on integers (VHDL's "/" truncates toward zero and "rem" takes the
-- dividend's sign; a negative remainder is then moved up by |d|, the quotient
-- down by one step toward -inf for d > 0, toward +inf for d < 0): in synthesis
-- one divider (numeric_std's conversions are wires), and in GHDL many times
-- faster than numeric_std's division of signed vectors.
architecture rtl of lpm_divide16 is
begin
  divide : process (numer_i, denom_i)
    variable n_v, d_v : integer range -2 ** 15 to 2 ** 15 - 1;
    variable q_v      : integer range -2 ** 15 to 2 ** 15;
    variable r_v      : integer range -2 ** 15 to 2 ** 15 - 1;
  begin
    n_v := to_integer(signed(numer_i));
    d_v := to_integer(signed(denom_i));
    if d_v = 0 then
      quotient_o <= (others => '1');
      remain_o   <= numer_i;
    elsif n_v = -2 ** 15 and d_v = -1 then     -- 32768 does not fit: wraps to 0x8000
      quotient_o <= x"8000";
      remain_o   <= (others => '0');
    else
      q_v := n_v / d_v;
      r_v := n_v rem d_v;
      if r_v < 0 then                          -- the remainder made positive
        if d_v > 0 then
          q_v := q_v - 1;
          r_v := r_v + d_v;
        else
          q_v := q_v + 1;
          r_v := r_v - d_v;
        end if;
      end if;
      quotient_o <= std_logic_vector(to_signed(q_v, 17)(15 downto 0));  -- 32768 (n = -32768, d < 0) wraps
      remain_o   <= std_logic_vector(to_unsigned(r_v, 16));
    end if;
  end process divide;
end architecture rtl;
