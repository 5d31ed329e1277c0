-- IO address decoder: one chip select per IO register of the DE2 + AmigoBot
-- map (docs/io-map.md), each high only during IO_CYCLE; none for an unmapped address.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity io_decoder is
  port (
    io_addr_i      : in  std_logic_vector(7 downto 0);  -- IR[7:0]
    io_cycle_i     : in  std_logic;                     -- the IO strobe
    cs_switches_o  : out std_logic;                     -- 0x00
    cs_leds_o      : out std_logic;                     -- 0x01
    cs_timer_o     : out std_logic;                     -- 0x02
    cs_xio_o       : out std_logic;                     -- 0x03
    cs_sevenseg_o  : out std_logic;                     -- 0x04
    cs_sevenseg2_o : out std_logic;                     -- 0x05
    cs_lcd_o       : out std_logic;                     -- 0x06 (hex mode)
    cs_gled_o      : out std_logic;                     -- 0x07
    cs_lcda_o      : out std_logic;                     -- 0x08 (ASCII_EN mode)
    cs_lposlow_o   : out std_logic;                     -- 0x80
    cs_lposhigh_o  : out std_logic;                     -- 0x81
    cs_lvel_o      : out std_logic;                     -- 0x82
    cs_lvelcmd_o   : out std_logic;                     -- 0x83
    cs_rposlow_o   : out std_logic;                     -- 0x88
    cs_rposhigh_o  : out std_logic;                     -- 0x89
    cs_rvel_o      : out std_logic;                     -- 0x8A
    cs_rvelcmd_o   : out std_logic;                     -- 0x8B
    cs_dist_o      : out std_logic_vector(7 downto 0);  -- bit i: DISTi at 0xA8 + i
    cs_sonaren_o   : out std_logic                      -- 0xB2
  );
end entity io_decoder;

architecture rtl of io_decoder is
  constant SWITCHES_c  : natural := 16#00#;
  constant LEDS_c      : natural := 16#01#;
  constant TIMER_c     : natural := 16#02#;
  constant XIO_c       : natural := 16#03#;
  constant SEVENSEG_c  : natural := 16#04#;
  constant SEVENSEG2_c : natural := 16#05#;
  constant LCD_c       : natural := 16#06#;
  constant GLED_c      : natural := 16#07#;
  constant LCDA_c      : natural := 16#08#;
  constant LPOSLOW_c   : natural := 16#80#;
  constant LPOSHIGH_c  : natural := 16#81#;
  constant LVEL_c      : natural := 16#82#;
  constant LVELCMD_c   : natural := 16#83#;
  constant RPOSLOW_c   : natural := 16#88#;
  constant RPOSHIGH_c  : natural := 16#89#;
  constant RVEL_c      : natural := 16#8A#;
  constant RVELCMD_c   : natural := 16#8B#;
  constant DIST0_c     : natural := 16#A8#;
  constant SONAREN_c   : natural := 16#B2#;

  signal addr : natural range 0 to 255;

  -- '1' when the strobe is up and the address is `a`
  function sel(strobe : std_logic; addr_v : natural; a : natural) return std_logic is
  begin
    if strobe = '1' and addr_v = a then
      return '1';
    end if;
    return '0';
  end function sel;
begin
  addr <= to_integer(unsigned(io_addr_i)) when is_x(io_addr_i) = false else 255;

  cs_switches_o  <= sel(io_cycle_i, addr, SWITCHES_c);
  cs_leds_o      <= sel(io_cycle_i, addr, LEDS_c);
  cs_timer_o     <= sel(io_cycle_i, addr, TIMER_c);
  cs_xio_o       <= sel(io_cycle_i, addr, XIO_c);
  cs_sevenseg_o  <= sel(io_cycle_i, addr, SEVENSEG_c);
  cs_sevenseg2_o <= sel(io_cycle_i, addr, SEVENSEG2_c);
  cs_lcd_o       <= sel(io_cycle_i, addr, LCD_c);
  cs_gled_o      <= sel(io_cycle_i, addr, GLED_c);
  cs_lcda_o      <= sel(io_cycle_i, addr, LCDA_c);
  cs_lposlow_o   <= sel(io_cycle_i, addr, LPOSLOW_c);
  cs_lposhigh_o  <= sel(io_cycle_i, addr, LPOSHIGH_c);
  cs_lvel_o      <= sel(io_cycle_i, addr, LVEL_c);
  cs_lvelcmd_o   <= sel(io_cycle_i, addr, LVELCMD_c);
  cs_rposlow_o   <= sel(io_cycle_i, addr, RPOSLOW_c);
  cs_rposhigh_o  <= sel(io_cycle_i, addr, RPOSHIGH_c);
  cs_rvel_o      <= sel(io_cycle_i, addr, RVEL_c);
  cs_rvelcmd_o   <= sel(io_cycle_i, addr, RVELCMD_c);
  cs_sonaren_o   <= sel(io_cycle_i, addr, SONAREN_c);

  dist_selects : for i in 0 to 7 generate
    cs_dist_o(i) <= sel(io_cycle_i, addr, DIST0_c + i);
  end generate dist_selects;
end architecture rtl;
