-- IO address decoder: one chip select per IO register of the DE2 + AmigoBot
-- map (docs/io-map.md), each high only during IO_CYCLE; none for an unmapped address.
library ieee;
use ieee.std_logic_1164.all;

entity io_decoder is
  port (
    io_addr_i      : in  std_logic_vector(7 downto 0);  -- IR[7:0]
    io_cycle_i     : in  std_logic;                     -- the IO strobe
    cs_switches_o  : out std_logic := '0';  -- 0x00
    cs_leds_o      : out std_logic := '0';  -- 0x01
    cs_timer_o     : out std_logic := '0';  -- 0x02
    cs_xio_o       : out std_logic := '0';  -- 0x03
    cs_sevenseg_o  : out std_logic := '0';  -- 0x04
    cs_sevenseg2_o : out std_logic := '0';  -- 0x05
    cs_lcd_o       : out std_logic := '0';  -- 0x06 (hex mode)
    cs_gled_o      : out std_logic := '0';  -- 0x07
    cs_lcda_o      : out std_logic := '0';  -- 0x08 (ASCII_EN mode)
    cs_lposlow_o   : out std_logic := '0';  -- 0x80
    cs_lposhigh_o  : out std_logic := '0';  -- 0x81
    cs_lvel_o      : out std_logic := '0';  -- 0x82
    cs_lvelcmd_o   : out std_logic := '0';  -- 0x83
    cs_rposlow_o   : out std_logic := '0';  -- 0x88
    cs_rposhigh_o  : out std_logic := '0';  -- 0x89
    cs_rvel_o      : out std_logic := '0';  -- 0x8A
    cs_rvelcmd_o   : out std_logic := '0';  -- 0x8B
    cs_dist_o      : out std_logic_vector(7 downto 0) := (others => '0');  -- bit i: DISTi at 0xA8 + i
    cs_sonaren_o   : out std_logic := '0'   -- 0xB2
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

  constant NONE_c : natural := 256;   -- no select is on

  -- the address as a number, NONE_c while it holds a metavalue ('L'/'H' read as 0/1,
  -- as numeric_std does); a loop over the bits: numeric_std's is_x and to_integer
  -- cost several times more in GHDL, at every strobe edge
  function address(v : std_logic_vector(7 downto 0)) return natural is
    variable n_v : natural range 0 to 255 := 0;
  begin
    for i in v'range loop
      case v(i) is
        when '0' | 'L' => n_v := 2 * n_v;
        when '1' | 'H' => n_v := 2 * n_v + 1;
        when others    => return NONE_c;
      end case;
    end loop;
    return n_v;
  end function address;
begin
  -- One process for every select. It runs only when the address or the strobe changes
  -- and assigns only the select that goes off and the one that goes on.
  decode : process (io_addr_i, io_cycle_i)
    variable on_v  : natural range 0 to NONE_c := NONE_c;   -- the address whose select is on
    variable new_v : natural range 0 to NONE_c;

    procedure drive(addr : natural; level : std_logic) is
    begin
      case addr is
        when SWITCHES_c  => cs_switches_o  <= level;
        when LEDS_c      => cs_leds_o      <= level;
        when TIMER_c     => cs_timer_o     <= level;
        when XIO_c       => cs_xio_o       <= level;
        when SEVENSEG_c  => cs_sevenseg_o  <= level;
        when SEVENSEG2_c => cs_sevenseg2_o <= level;
        when LCD_c       => cs_lcd_o       <= level;
        when GLED_c      => cs_gled_o      <= level;
        when LCDA_c      => cs_lcda_o      <= level;
        when LPOSLOW_c   => cs_lposlow_o   <= level;
        when LPOSHIGH_c  => cs_lposhigh_o  <= level;
        when LVEL_c      => cs_lvel_o      <= level;
        when LVELCMD_c   => cs_lvelcmd_o   <= level;
        when RPOSLOW_c   => cs_rposlow_o   <= level;
        when RPOSHIGH_c  => cs_rposhigh_o  <= level;
        when RVEL_c      => cs_rvel_o      <= level;
        when RVELCMD_c   => cs_rvelcmd_o   <= level;
        when SONAREN_c   => cs_sonaren_o   <= level;
        when DIST0_c to DIST0_c + 7 => cs_dist_o(addr - DIST0_c) <= level;
        when others      => null;            -- unmapped: no select
      end case;
    end procedure drive;
  begin
    new_v := NONE_c;
    if io_cycle_i = '1' then
      new_v := address(io_addr_i);
    end if;
    if new_v /= on_v then
      drive(on_v, '0');
      drive(new_v, '1');
      on_v := new_v;
    end if;
  end process decode;
end architecture rtl;
