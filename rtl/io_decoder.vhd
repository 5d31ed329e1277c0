-- IO address decoder of the DE2bot: IR[7:0] qualified by IO_CYCLE, one chip select per
-- board device and one per robot range (0x80..0x8F, 0xA0..0xB7); BOARD_PROFILE drops 0x05/0x08.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity io_decoder is
  generic (
    BOARD_PROFILE : natural range 0 to 2 := 1   -- 0 course (no SEVENSEG2, no GLED), 1 seed, 2 seed-fixed
  );
  port (
    io_addr_i      : in  std_logic_vector(7 downto 0);  -- IR[7:0]
    io_cycle_i     : in  std_logic;                     -- the IO strobe
    cs_switches_o  : out std_logic;  -- 0x00
    cs_leds_o      : out std_logic;  -- 0x01
    cs_timer_o     : out std_logic;  -- 0x02
    cs_xio_o       : out std_logic;  -- 0x03
    cs_sevenseg_o  : out std_logic;  -- 0x04
    cs_sevenseg2_o : out std_logic;  -- 0x05 (not in the course profile)
    cs_lcd_o       : out std_logic;  -- 0x06
    cs_gled_o      : out std_logic;  -- 0x08 (not in the course profile); 0x07 is nothing
    cs_robot_o     : out std_logic;  -- 0x80..0x8F (robot_io decodes io_addr(3:0))
    cs_sonar_o     : out std_logic   -- 0xA0..0xB7 (sonar decodes io_addr(4:0))
  );
end entity io_decoder;

architecture rtl of io_decoder is
  constant HAS_EXTRAS_c : boolean := BOARD_PROFILE /= 0;   -- SEVENSEG2 and GLED

  function sel(hit : boolean) return std_logic is
  begin
    if hit then
      return '1';
    end if;
    return '0';
  end function sel;
begin
  -- the address compared as bits (an integer's range test is a signed compare in the
  -- netlist, which the Verilator engine evaluates at every clock)
  cs_switches_o  <= io_cycle_i and sel(io_addr_i = x"00");
  cs_leds_o      <= io_cycle_i and sel(io_addr_i = x"01");
  cs_timer_o     <= io_cycle_i and sel(io_addr_i = x"02");
  cs_xio_o       <= io_cycle_i and sel(io_addr_i = x"03");
  cs_sevenseg_o  <= io_cycle_i and sel(io_addr_i = x"04");
  cs_sevenseg2_o <= io_cycle_i and sel(HAS_EXTRAS_c and io_addr_i = x"05");
  cs_lcd_o       <= io_cycle_i and sel(io_addr_i = x"06");
  cs_gled_o      <= io_cycle_i and sel(HAS_EXTRAS_c and io_addr_i = x"08");
  cs_robot_o     <= io_cycle_i and sel(io_addr_i(7 downto 4) = "1000");                   -- 0x80..0x8F
  cs_sonar_o     <= io_cycle_i and sel(unsigned(io_addr_i) - 16#A0# < 16#18#);          -- 0xA0..0xB7 (8 bits, wrapping)
end architecture rtl;
