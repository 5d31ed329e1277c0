-- lpm_clshift16: a 16-bit combinational barrel shifter; a plain numeric_std
-- stand-in for Altera's LPM_CLSHIFT, with the same generic and polarities:
-- SHIFTTYPE "LOGICAL" (zeros shifted in), "ROTATE" or "ARITHMETIC" (a right
-- shift copies bit 15); direction_i '0' = left, '1' = right.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity lpm_clshift16 is
  generic (SHIFTTYPE : string := "LOGICAL");  -- "LOGICAL", "ROTATE" or "ARITHMETIC"
  port (
    data_i      : in  std_logic_vector(15 downto 0);
    distance_i  : in  std_logic_vector(3 downto 0);   -- 0..15
    direction_i : in  std_logic;                      -- '0' left, '1' right
    result_o    : out std_logic_vector(15 downto 0)
  );
end entity lpm_clshift16;

architecture rtl of lpm_clshift16 is
begin
  assert SHIFTTYPE = "LOGICAL" or SHIFTTYPE = "ROTATE" or SHIFTTYPE = "ARITHMETIC"
    report "lpm_clshift16: SHIFTTYPE must be ""LOGICAL"", ""ROTATE"" or ""ARITHMETIC"", not """
           & SHIFTTYPE & """"
    severity failure;

  shift : process (data_i, distance_i, direction_i)
    variable n_v : natural range 0 to 15;
  begin
    n_v := to_integer(unsigned(distance_i));
    if SHIFTTYPE = "ROTATE" then
      if direction_i = '1' then
        result_o <= std_logic_vector(rotate_right(unsigned(data_i), n_v));
      else
        result_o <= std_logic_vector(rotate_left(unsigned(data_i), n_v));
      end if;
    elsif SHIFTTYPE = "ARITHMETIC" then
      if direction_i = '1' then
        result_o <= std_logic_vector(shift_right(signed(data_i), n_v));
      else
        result_o <= std_logic_vector(shift_left(signed(data_i), n_v));
      end if;
    else
      if direction_i = '1' then
        result_o <= std_logic_vector(shift_right(unsigned(data_i), n_v));
      else
        result_o <= std_logic_vector(shift_left(unsigned(data_i), n_v));
      end if;
    end if;
  end process shift;
end architecture rtl;
