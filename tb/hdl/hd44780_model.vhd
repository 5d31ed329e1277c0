-- Behavioural HD44780 (16x2, 8-bit bus, write only) for simulation: decodes the LCD pins
-- into the text a person sees, as plain ports (character 0 in the top bits), and
-- with CHECK_TIMING counts violations of the datasheet's E and execution-time rules.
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

  -- the 32-bit write count as bits by byte look-ups (numeric_std's to_unsigned of 32
  -- bits costs over a thousand instructions in GHDL, at every write)
  type byte_table_t is array (0 to 255) of std_logic_vector(7 downto 0);
  function byte_table return byte_table_t is
    variable t_v : byte_table_t;
  begin
    for n in t_v'range loop
      t_v(n) := std_logic_vector(to_unsigned(n, 8));
    end loop;
    return t_v;
  end function byte_table;
  constant BYTES_c : byte_table_t := byte_table;

  function count_bits(n : natural) return std_logic_vector is
  begin
    return BYTES_c(n / 2 ** 24 mod 256) & BYTES_c(n / 2 ** 16 mod 256) & BYTES_c(n / 256 mod 256) & BYTES_c(n mod 256);
  end function count_bits;

  -- the data pins' value (checked for metavalues before)
  function byte_value(v : std_logic_vector(7 downto 0)) return natural is
    variable n_v : natural range 0 to 255 := 0;
  begin
    for i in v'range loop
      n_v := 2 * n_v;
      if v(i) = '1' or v(i) = 'H' then
        n_v := n_v + 1;
      end if;
    end loop;
    return n_v;
  end function byte_value;

  -- datasheet minimums (HD44780U, the slower 2.7-4.5 V column)
  constant T_PWEH_c   : time := 450 ns;   -- E high
  constant T_AS_c     : time := 60 ns;    -- RS before E rises
  constant T_DSW_c    : time := 195 ns;   -- data before E falls
  constant T_CYCE_c   : time := 1000 ns;  -- E cycle
  constant T_CMD_c    : time := 37 us;    -- most instructions
  constant T_CLEAR_c  : time := 1520 us;  -- clear display, return home
begin
  model : process
    type ddram_t is array (0 to 127) of std_logic_vector(7 downto 0);
    variable ddram_v      : ddram_t := (others => SPACE_c);
    variable addr_v       : natural range 0 to 127 := 0;    -- address counter (DDRAM)
    variable cgram_v      : boolean := false;               -- data writes go to CGRAM
    variable increment_v  : boolean := true;
    variable shift_on_v   : boolean := false;               -- entry mode S
    variable display_on_v : boolean := false;
    variable two_lines_v  : boolean := false;
    variable shift_v      : natural range 0 to 39 := 0;     -- display shift
    variable writes_v     : natural := 0;
    variable errors_v     : natural range 0 to 65535 := 0;
    variable busy_until_v : time := 0 ns;
    variable e_rise_v     : time := -1 sec;
    variable l1_v, l2_v   : std_logic_vector(127 downto 0);
    variable d_v          : natural range 0 to 255;
    variable dirty_v      : boolean := true;                -- the visible text may have changed

    procedure violation(msg : string) is
    begin
      if CHECK_TIMING then
        report "hd44780_model: " & msg severity warning;
        if errors_v < 65535 then
          errors_v := errors_v + 1;
          violations_o <= std_logic_vector(to_unsigned(errors_v, 16));
        end if;
      end if;
    end procedure violation;

    procedure step_address(up : boolean) is
    begin
      if two_lines_v then   -- 0x00..0x27 and 0x40..0x67
        if up then
          if addr_v = 16#27# then addr_v := 16#40#;
          elsif addr_v = 16#67# then addr_v := 16#00#;
          else addr_v := addr_v + 1; end if;
        else
          if addr_v = 16#40# then addr_v := 16#27#;
          elsif addr_v = 16#00# then addr_v := 16#67#;
          else addr_v := addr_v - 1; end if;
        end if;
      else                  -- 0x00..0x4F
        if up then addr_v := (addr_v + 1) mod 80;
        else addr_v := (addr_v + 79) mod 80; end if;
      end if;
    end procedure step_address;

    procedure shift_display(left : boolean) is
    begin
      dirty_v := true;
      if left then shift_v := (shift_v + 1) mod 40;
      else shift_v := (shift_v + 39) mod 40; end if;
    end procedure shift_display;

    procedure power_on_reset is
    begin
      ddram_v      := (others => SPACE_c);
      addr_v       := 0;
      cgram_v      := false;
      increment_v  := true;
      shift_on_v   := false;
      display_on_v := false;
      two_lines_v  := false;
      shift_v      := 0;
      writes_v     := 0;
      busy_until_v := now + 15 ms;   -- the power-on wait
      dirty_v      := true;
      writes_o     <= (others => '0');
    end procedure power_on_reset;

    procedure publish is
      variable a1_v, a2_v : natural;
    begin
      if not dirty_v then
        return;
      end if;
      dirty_v := false;
      for i in 0 to 15 loop
        if two_lines_v then
          a1_v := (shift_v + i) mod 40;
          a2_v := 16#40# + (shift_v + i) mod 40;
        else
          a1_v := (shift_v + i) mod 80;
          a2_v := 127;               -- one-line mode: row 2 shows nothing
        end if;
        if display_on_v and lcd_on_i = '1' then
          l1_v(127 - 8 * i downto 120 - 8 * i) := ddram_v(a1_v);
          if two_lines_v then
            l2_v(127 - 8 * i downto 120 - 8 * i) := ddram_v(a2_v);
          else
            l2_v(127 - 8 * i downto 120 - 8 * i) := SPACE_c;
          end if;
        else
          l1_v(127 - 8 * i downto 120 - 8 * i) := SPACE_c;
          l2_v(127 - 8 * i downto 120 - 8 * i) := SPACE_c;
        end if;
      end loop;
      line1_o <= l1_v;
      line2_o <= l2_v;
    end procedure publish;
  begin
    publish;
    loop
      wait on lcd_on_i, lcd_en_i;
      if lcd_on_i'event then
        power_on_reset;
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
          if writes_v < integer'high then
            writes_v := writes_v + 1;
          end if;
          writes_o <= count_bits(writes_v);
          d_v      := byte_value(lcd_data_i);
          busy_until_v := now + T_CMD_c;
          if lcd_rs_i = '0' and d_v < 16#40# then
            dirty_v := true;                    -- an instruction that may change what shows
          end if;
          if lcd_rs_i = '1' then                -- data write
            if not cgram_v then
              if ddram_v(addr_v) /= lcd_data_i then
                ddram_v(addr_v) := lcd_data_i;
                dirty_v := true;
              end if;
              step_address(increment_v);
              if shift_on_v then
                shift_display(increment_v);
              end if;
            end if;
          elsif d_v >= 16#80# then              -- set DDRAM address (the text stays as it is)
            cgram_v := false;
            addr_v  := d_v mod 128;
          elsif d_v >= 16#40# then              -- set CGRAM address
            cgram_v := true;
          elsif d_v >= 16#20# then              -- function set
            two_lines_v := (d_v / 8) mod 2 = 1;
            if (d_v / 16) mod 2 = 0 then
              report "hd44780_model: 4-bit interface selected, not modelled" severity warning;
            end if;
          elsif d_v >= 16#10# then              -- cursor or display shift
            if (d_v / 8) mod 2 = 1 then
              shift_display((d_v / 4) mod 2 = 0);
            else
              step_address((d_v / 4) mod 2 = 1);
            end if;
          elsif d_v >= 16#08# then              -- display on/off control
            display_on_v := (d_v / 4) mod 2 = 1;
          elsif d_v >= 16#04# then              -- entry mode set
            increment_v := (d_v / 2) mod 2 = 1;
            shift_on_v  := d_v mod 2 = 1;
          elsif d_v >= 16#02# then              -- return home
            addr_v  := 0;
            cgram_v := false;
            shift_v := 0;
            busy_until_v := now + T_CLEAR_c;
          elsif d_v = 16#01# then               -- clear display
            ddram_v     := (others => SPACE_c);
            addr_v      := 0;
            cgram_v     := false;
            increment_v := true;
            shift_v     := 0;
            busy_until_v := now + T_CLEAR_c;
          end if;
        end if;
      end if;
      publish;
    end loop;
  end process model;
end architecture behavioural;
