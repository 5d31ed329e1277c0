-- The one HDL HD44780 (16x2, 8-bit bus, write only): decodes the LCD pins into the text
-- a person sees, as plain ports (character 0 in the top bits). Both engines simulate this
-- text: GHDL as it is (tb/hdl/board_sim.vhd, tb/hdl/lcd_bench.vhd), Verilator as GHDL
-- converts it (ghdl --synth --out=verilog: tb/cosim/run_verilator.py), so the decoding is
-- written synthesizably: the module's state is registered on E's falling edge (the
-- moment the HD44780 latches a write) and reset while LCD_ON is low (the module's power).
-- With CHECK_TIMING the simulation-only checker below (not converted: translate_off)
-- counts violations of the datasheet's E and execution-time rules.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity hd44780_model is
  generic (
    CHECK_TIMING : boolean := false
  );
  port (
    lcd_on_i     : in  std_logic;                       -- module power
    lcd_rs_i     : in  std_logic;
    lcd_rw_i     : in  std_logic;                       -- must be low
    lcd_en_i     : in  std_logic;                       -- latched on the falling edge
    lcd_data_i   : in  std_logic_vector(7 downto 0);
    line1_o      : out std_logic_vector(127 downto 0);  -- visible row 1, char 0 in bits 127..120
    line2_o      : out std_logic_vector(127 downto 0);  -- visible row 2
    writes_o     : out std_logic_vector(31 downto 0) := (others => '0');  -- bus writes since power-on
    violations_o : out std_logic_vector(15 downto 0) := (others => '0')   -- timing violations (CHECK_TIMING)
  );
end entity hd44780_model;

architecture behavioural of hd44780_model is
  constant SPACE_c : std_logic_vector(7 downto 0) := x"20";
  type ddram_t is array (0 to 127) of std_logic_vector(7 downto 0);

  -- the address counter after a write or a cursor shift: two-line mode steps through
  -- 0x00..0x27 and 0x40..0x67, one-line mode through 0x00..0x4F
  function stepped(a : natural range 0 to 127; up, two_lines : boolean) return natural is
  begin
    if two_lines then
      if up then
        if a = 16#27# then return 16#40#; elsif a = 16#67# then return 0; elsif a = 127 then return 0; end if;
        return a + 1;
      end if;
      if a = 16#40# then return 16#27#; elsif a = 0 then return 16#67#; end if;
      return a - 1;
    end if;
    if up then                                   -- (a + 1) mod 80
      if a >= 79 then return a - 79; end if;
      return a + 1;
    end if;
    if a >= 81 then return a - 81; end if;       -- (a + 79) mod 80
    if a = 0 then return 79; end if;
    return a - 1;
  end function stepped;

  -- the display shift after a shift instruction (or a write with entry mode S)
  function shifted(s : natural range 0 to 39; left : boolean) return natural is
  begin
    if left then
      if s = 39 then return 0; end if;
      return s + 1;
    end if;
    if s = 0 then return 39; end if;
    return s - 1;
  end function shifted;

  signal ddram      : ddram_t := (others => SPACE_c);
  signal addr       : natural range 0 to 127 := 0;     -- address counter (DDRAM)
  signal cgram      : boolean := false;                -- data writes go to CGRAM
  signal increment  : boolean := true;
  signal shift_on   : boolean := false;                -- entry mode S
  signal display_on : boolean := false;
  signal two_lines  : boolean := false;
  signal shift      : natural range 0 to 39 := 0;      -- display shift
  signal writes     : unsigned(31 downto 0) := (others => '0');
  signal violations : std_logic_vector(15 downto 0) := (others => '0');   -- the checker's count
begin
  -- the module: each write latched at E's fall; powered off = reset (display off, one
  -- line, DDRAM blank)
  decode : process (lcd_on_i, lcd_en_i)
    variable d_v : natural range 0 to 255;
  begin
    if lcd_on_i /= '1' then
      ddram      <= (others => SPACE_c);
      addr       <= 0;
      cgram      <= false;
      increment  <= true;
      shift_on   <= false;
      display_on <= false;
      two_lines  <= false;
      shift      <= 0;
      writes     <= (others => '0');
    elsif falling_edge(lcd_en_i) then
      if lcd_rw_i = '0' and not is_x(lcd_data_i) and not is_x(lcd_rs_i) then
        writes <= writes + 1;
        d_v := to_integer(unsigned(lcd_data_i));
        if lcd_rs_i = '1' then                  -- data write
          if not cgram then
            ddram(addr) <= lcd_data_i;
            addr <= stepped(addr, increment, two_lines);
            if shift_on then
              shift <= shifted(shift, increment);
            end if;
          end if;
        elsif d_v >= 16#80# then                -- set DDRAM address
          cgram <= false;
          addr  <= d_v - 16#80#;
        elsif d_v >= 16#40# then                -- set CGRAM address
          cgram <= true;
        elsif d_v >= 16#20# then                -- function set
          two_lines <= lcd_data_i(3) = '1';
        elsif d_v >= 16#10# then                -- cursor or display shift
          if lcd_data_i(3) = '1' then
            shift <= shifted(shift, lcd_data_i(2) = '0');
          else
            addr <= stepped(addr, lcd_data_i(2) = '1', two_lines);
          end if;
        elsif d_v >= 16#08# then                -- display on/off control
          display_on <= lcd_data_i(2) = '1';
        elsif d_v >= 16#04# then                -- entry mode set
          increment <= lcd_data_i(1) = '1';
          shift_on  <= lcd_data_i(0) = '1';
        elsif d_v >= 16#02# then                -- return home
          addr  <= 0;
          cgram <= false;
          shift <= 0;
        elsif d_v = 16#01# then                 -- clear display
          ddram     <= (others => SPACE_c);
          addr      <= 0;
          cgram     <= false;
          increment <= true;
          shift     <= 0;
        end if;
      end if;
    end if;
  end process decode;

  -- what shows: 16 characters of each line from the display shift on (spaces when off;
  -- display_on is false while LCD_ON is low: the power-off reset above, so the lines read
  -- only the module's own state, which changes at E's falls and LCD_ON's changes only)
  show : process (display_on, two_lines, shift, ddram)
    variable l1_v, l2_v : std_logic_vector(127 downto 0);
    variable a_v        : natural range 0 to 63;
  begin
    for i in 0 to 15 loop
      a_v := shift + i;
      l1_v(127 - 8 * i downto 120 - 8 * i) := SPACE_c;
      l2_v(127 - 8 * i downto 120 - 8 * i) := SPACE_c;
      if display_on then
        if two_lines then                       -- (shift + i) mod 40 on each line
          if a_v >= 40 then
            a_v := a_v - 40;
          end if;
          l1_v(127 - 8 * i downto 120 - 8 * i) := ddram(a_v);
          l2_v(127 - 8 * i downto 120 - 8 * i) := ddram(16#40# + a_v);
        else                                    -- one line of 80: row 2 shows nothing
          l1_v(127 - 8 * i downto 120 - 8 * i) := ddram(a_v);
        end if;
      end if;
    end loop;
    line1_o <= l1_v;
    line2_o <= l2_v;
  end process show;

  writes_o     <= std_logic_vector(writes);
  violations_o <= violations;

  -- pragma translate_off
  -- simulation only: the datasheet's rules (HD44780U, the slower 2.7-4.5 V column)
  check : process
    constant T_PWEH_c  : time := 450 ns;   -- E high
    constant T_AS_c    : time := 60 ns;    -- RS before E rises
    constant T_DSW_c   : time := 195 ns;   -- data before E falls
    constant T_CYCE_c  : time := 1000 ns;  -- E cycle
    constant T_CMD_c   : time := 37 us;    -- most instructions
    constant T_CLEAR_c : time := 1520 us;  -- clear display, return home
    variable errors_v     : natural range 0 to 65535 := 0;
    variable busy_until_v : time := 0 ns;
    variable e_rise_v     : time := -1 sec;
    variable d_v          : natural range 0 to 255;

    procedure violation(msg : string) is
    begin
      if CHECK_TIMING then
        report "hd44780_model: " & msg severity warning;
        if errors_v < 65535 then
          errors_v := errors_v + 1;
          violations <= std_logic_vector(to_unsigned(errors_v, 16));
        end if;
      end if;
    end procedure violation;
  begin
    loop
      wait on lcd_on_i, lcd_en_i;
      if lcd_on_i'event then
        busy_until_v := now + 15 ms;            -- the power-on wait
      elsif lcd_on_i = '1' and rising_edge(lcd_en_i) then
        if now - e_rise_v < T_CYCE_c then
          violation("E cycle shorter than tcycE");
        end if;
        e_rise_v := now;
        if now < busy_until_v then
          violation("E rose while the module is busy");
        end if;
        if lcd_rs_i'last_event < T_AS_c then
          violation("RS changed less than tAS before E rose");
        end if;
      elsif lcd_on_i = '1' and falling_edge(lcd_en_i) then
        if now - e_rise_v < T_PWEH_c then
          violation("E high shorter than PWEH");
        end if;
        if lcd_data_i'last_event < T_DSW_c then
          violation("data changed less than tDSW before E fell");
        end if;
        if lcd_rw_i /= '0' then
          violation("RW is not low (reads are not modelled)");
        elsif is_x(lcd_data_i) or is_x(lcd_rs_i) then
          violation("RS or D undefined when E fell");
        else
          d_v := to_integer(unsigned(lcd_data_i));
          busy_until_v := now + T_CMD_c;
          if lcd_rs_i = '0' and d_v >= 16#01# and d_v < 16#04# then
            busy_until_v := now + T_CLEAR_c;     -- clear display, return home
          end if;
          if lcd_rs_i = '0' and d_v >= 16#20# and d_v < 16#40# and lcd_data_i(4) = '0' then
            report "hd44780_model: 4-bit interface selected, not modelled" severity warning;
          end if;
        end if;
      end if;
    end loop;
  end process check;
  -- pragma translate_on
end architecture behavioural;
