-- mif_pkg: a reader of Quartus Memory Initialization Files (.mif), for the
-- initial value of a memory (simulation and synthesis alike).
--
-- Accepted: the header statements DEPTH, WIDTH, ADDRESS_RADIX, DATA_RADIX
-- (radix HEX, UNS, DEC (signed data allowed), BIN or OCT; the defaults are
-- Quartus's: ADDRESS_RADIX = HEX, DATA_RADIX = HEX), then CONTENT BEGIN ... END;
-- whose entries are `addr : value;`, `addr : v0 v1 ...;` (consecutive words),
-- `[a..b] : value;` (a range) and `[a..b] : v0 v1 ...;` (the values repeated
-- over the range). Comments: `--` to the end of the line and `% ... %` blocks.
-- Keywords are case-insensitive. Words not listed are 0.
-- Any error (the file cannot be opened, a syntax error, an address or value
-- out of range) stops the simulation with `report "<file>:<line>: ..."
-- severity failure`.
library std;
use std.textio.all;

package mif_pkg is
  type mif_words_t is array (natural range <>) of natural;

  -- The DEPTH words of the .mif file at PATH, each WIDTH (1..30) bits wide;
  -- PATH = "" gives all zeros.
  impure function mif_read(path : string; depth : positive; width : positive) return mif_words_t;
end package mif_pkg;

package body mif_pkg is

  type token_kind_t is (TK_WORD, TK_EQUAL, TK_SEMI, TK_COLON, TK_LBRACKET, TK_RBRACKET,
                        TK_RANGE, TK_MINUS, TK_EOF);

  function upper(c : character) return character is
  begin
    if c >= 'a' and c <= 'z' then
      return character'val(character'pos(c) - 32);
    end if;
    return c;
  end function upper;

  function is_word_char(c : character) return boolean is
  begin
    return (c >= '0' and c <= '9') or (c >= 'A' and c <= 'Z') or (c >= 'a' and c <= 'z') or c = '_';
  end function is_word_char;

  -- value of digit C (upper case) or -1
  function digit_value(c : character) return integer is
  begin
    if c >= '0' and c <= '9' then
      return character'pos(c) - character'pos('0');
    elsif c >= 'A' and c <= 'F' then
      return character'pos(c) - character'pos('A') + 10;
    end if;
    return -1;
  end function digit_value;

  impure function mif_read(path : string; depth : positive; width : positive) return mif_words_t is
    constant MAX_WORD_c : natural := 64;
    file     mif_file   : text;
    variable status_v   : file_open_status;
    variable words_v    : mif_words_t(0 to depth - 1) := (others => 0);
    variable line_v     : line;
    variable pos_v      : natural := 0;        -- next character of line_v.all
    variable line_no_v  : natural := 0;
    variable eof_v      : boolean := false;
    variable in_block_v : boolean := false;    -- inside a % ... % comment
    variable block_line_v : natural := 0;
    -- current token
    variable kind_v     : token_kind_t;
    variable tok_v      : string(1 to MAX_WORD_c);
    variable tok_len_v  : natural := 0;
    variable tok_line_v : natural := 0;
    -- header
    variable file_depth_v : natural := depth;
    variable file_width_v : natural := width;
    variable addr_radix_v : positive := 16;
    variable data_radix_v : positive := 16;
    variable data_signed_v : boolean := false;
    -- content
    variable first_v, last_v, count_v, value_v : integer;
    type value_list_t is array (0 to 1023) of natural;
    variable values_v   : value_list_t;
    variable negative_v : boolean;

    procedure fail(msg : string) is
    begin
      report "mif_pkg: " & path & ":" & integer'image(tok_line_v) & ": " & msg severity failure;
    end procedure fail;

    impure function token_text return string is
    begin
      case kind_v is
        when TK_WORD     => return "'" & tok_v(1 to tok_len_v) & "'";
        when TK_EQUAL    => return "'='";
        when TK_SEMI     => return "';'";
        when TK_COLON    => return "':'";
        when TK_LBRACKET => return "'['";
        when TK_RBRACKET => return "']'";
        when TK_RANGE    => return "'..'";
        when TK_MINUS    => return "'-'";
        when TK_EOF      => return "the end of the file";
      end case;
    end function token_text;

    -- next character position with text, reading lines as needed; false at EOF
    impure function more_text return boolean is
    begin
      loop
        if line_v /= null and pos_v <= line_v'high then
          return true;
        end if;
        if endfile(mif_file) then
          return false;
        end if;
        if line_v /= null then
          deallocate(line_v);
        end if;
        readline(mif_file, line_v);
        line_no_v := line_no_v + 1;
        pos_v := line_v'low;
      end loop;
    end function more_text;

    procedure next_token is
      variable c : character;
    begin
      tok_len_v := 0;
      loop
        if not more_text then
          tok_line_v := line_no_v;
          if in_block_v then
            tok_line_v := block_line_v;
            fail("a % comment is not closed");
          end if;
          kind_v := TK_EOF;
          return;
        end if;
        c := line_v(pos_v);
        if in_block_v then
          pos_v := pos_v + 1;
          if c = '%' then
            in_block_v := false;
          end if;
        elsif c = '%' then
          in_block_v   := true;
          block_line_v := line_no_v;
          pos_v := pos_v + 1;
        elsif c = '-' and pos_v < line_v'high and line_v(pos_v + 1) = '-' then
          pos_v := line_v'high + 1;              -- comment to the end of the line
        elsif c = ' ' or c = HT or c = CR or c = LF or c = FF or c = VT or c = NUL then
          pos_v := pos_v + 1;
        else
          exit;
        end if;
      end loop;
      tok_line_v := line_no_v;
      pos_v := pos_v + 1;
      case c is
        when '=' => kind_v := TK_EQUAL;
        when ';' => kind_v := TK_SEMI;
        when ':' => kind_v := TK_COLON;
        when '[' => kind_v := TK_LBRACKET;
        when ']' => kind_v := TK_RBRACKET;
        when '-' => kind_v := TK_MINUS;
        when '.' =>
          if pos_v <= line_v'high and line_v(pos_v) = '.' then
            pos_v  := pos_v + 1;
            kind_v := TK_RANGE;
          else
            fail("'.' where '..' was expected");
          end if;
        when others =>
          if not is_word_char(c) then
            fail("unexpected character '" & c & "'");
          end if;
          kind_v := TK_WORD;
          tok_len_v := 1;
          tok_v(1) := upper(c);
          while pos_v <= line_v'high and is_word_char(line_v(pos_v)) loop
            if tok_len_v = MAX_WORD_c then
              fail("a word longer than " & integer'image(MAX_WORD_c) & " characters");
            end if;
            tok_len_v := tok_len_v + 1;
            tok_v(tok_len_v) := upper(line_v(pos_v));
            pos_v := pos_v + 1;
          end loop;
      end case;
    end procedure next_token;

    impure function word_is(w : string) return boolean is
    begin
      return kind_v = TK_WORD and tok_v(1 to tok_len_v) = w;
    end function word_is;

    procedure expect(k : token_kind_t; what : string) is
    begin
      next_token;
      if kind_v /= k then
        fail(what & " expected, found " & token_text);
      end if;
    end procedure expect;

    -- the current word as a number in RADIX, at most LIMIT
    impure function number(radix : positive; limit : natural; what : string) return natural is
      variable acc_v : natural := 0;
      variable d_v   : integer;
    begin
      if kind_v /= TK_WORD then
        fail(what & " expected, found " & token_text);
      end if;
      for i in 1 to tok_len_v loop
        d_v := digit_value(tok_v(i));
        if d_v < 0 or d_v >= radix then
          fail(what & " " & token_text & " is not a base-" & integer'image(radix) & " number");
        end if;
        if acc_v > (limit - d_v) / radix then
          fail(what & " " & token_text & " is out of range (at most " & integer'image(limit) & ")");
        end if;
        acc_v := acc_v * radix + d_v;
      end loop;
      return acc_v;
    end function number;

    impure function radix_of(what : string) return positive is
    begin
      if word_is("HEX") then
        return 16;
      elsif word_is("UNS") or word_is("DEC") then
        return 10;
      elsif word_is("BIN") then
        return 2;
      elsif word_is("OCT") then
        return 8;
      end if;
      fail(what & " must be HEX, UNS, DEC, BIN or OCT, not " & token_text);
      return 16;
    end function radix_of;

  begin
    if path = "" then
      return words_v;
    end if;
    assert width <= 30 report "mif_pkg: WIDTH " & integer'image(width) & " is wider than 30 bits"
      severity failure;
    file_open(status_v, mif_file, path, read_mode);
    if status_v /= open_ok then
      report "mif_pkg: cannot open the memory initialisation file """ & path & """ ("
             & file_open_status'image(status_v) & ")" severity failure;
      return words_v;
    end if;

    -- header: NAME = value; ... up to CONTENT BEGIN
    loop
      next_token;
      if word_is("CONTENT") then
        expect(TK_WORD, "BEGIN");
        if not word_is("BEGIN") then
          fail("BEGIN expected after CONTENT, found " & token_text);
        end if;
        exit;
      elsif word_is("DEPTH") then
        expect(TK_EQUAL, "'='");
        next_token;
        file_depth_v := number(10, depth, "DEPTH");
        if file_depth_v = 0 then
          fail("DEPTH must be at least 1");
        end if;
        expect(TK_SEMI, "';'");
      elsif word_is("WIDTH") then
        expect(TK_EQUAL, "'='");
        next_token;
        file_width_v := number(10, 64, "WIDTH");
        if file_width_v /= width then
          fail("WIDTH = " & integer'image(file_width_v) & " but the memory is "
               & integer'image(width) & " bits wide");
        end if;
        expect(TK_SEMI, "';'");
      elsif word_is("ADDRESS_RADIX") then
        expect(TK_EQUAL, "'='");
        next_token;
        addr_radix_v := radix_of("ADDRESS_RADIX");
        expect(TK_SEMI, "';'");
      elsif word_is("DATA_RADIX") then
        expect(TK_EQUAL, "'='");
        next_token;
        data_radix_v  := radix_of("DATA_RADIX");
        data_signed_v := word_is("DEC");
        expect(TK_SEMI, "';'");
      elsif kind_v = TK_EOF then
        fail("CONTENT BEGIN not found");
      else
        fail("DEPTH, WIDTH, ADDRESS_RADIX, DATA_RADIX or CONTENT expected, found " & token_text);
      end if;
    end loop;

    -- content: entries up to END;
    loop
      next_token;
      if word_is("END") then
        expect(TK_SEMI, "';' after END");
        exit;
      elsif kind_v = TK_LBRACKET then
        next_token;
        first_v := number(addr_radix_v, file_depth_v - 1, "address");
        expect(TK_RANGE, "'..'");
        next_token;
        last_v := number(addr_radix_v, file_depth_v - 1, "address");
        if last_v < first_v then
          fail("the range [a..b] ends before it starts");
        end if;
        expect(TK_RBRACKET, "']'");
      elsif kind_v = TK_WORD then
        first_v := number(addr_radix_v, file_depth_v - 1, "address");
        last_v  := -1;                             -- single address
      elsif kind_v = TK_EOF then
        fail("END; not found");
      else
        fail("an address or END expected, found " & token_text);
      end if;
      expect(TK_COLON, "':'");
      -- values up to ';'
      count_v := 0;
      loop
        next_token;
        exit when kind_v = TK_SEMI and count_v > 0;
        negative_v := false;
        if kind_v = TK_MINUS and data_signed_v then
          negative_v := true;
          next_token;
        end if;
        if count_v > values_v'high then
          fail("more than " & integer'image(values_v'length) & " values in one entry");
        end if;
        if negative_v then
          value_v := number(10, 2 ** (width - 1), "value");
          if value_v > 0 then
            value_v := 2 ** width - value_v;
          end if;
        else
          value_v := number(data_radix_v, 2 ** width - 1, "value");
        end if;
        values_v(count_v) := value_v;
        count_v := count_v + 1;
      end loop;
      if last_v < 0 then                           -- addr : v0 v1 ... at consecutive addresses
        if first_v + count_v > file_depth_v then
          fail(integer'image(count_v) & " values from address " & integer'image(first_v)
               & " run past the end of the memory (DEPTH " & integer'image(file_depth_v) & ")");
        end if;
        for i in 0 to count_v - 1 loop
          words_v(first_v + i) := values_v(i);
        end loop;
      else                                         -- [a..b] : v0 v1 ... repeated over the range
        for i in 0 to last_v - first_v loop
          words_v(first_v + i) := values_v(i mod count_v);
        end loop;
      end if;
    end loop;
    file_close(mif_file);
    return words_v;
  end function mif_read;

end package body mif_pkg;
