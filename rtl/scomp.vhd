-- scomp: the SCOMP 16-bit accumulator CPU (2011 ECE 2031 DE2 version with the
-- seed's MULT/MLO/MHI/DIV/REM/SHIFT2/SHIFT3), 1024 x 16 memory from a .mif,
-- an 8-entry return stack and the IO bus. Contract: shared/spec/scomp-isa.md;
-- microarchitecture and choices: docs/scomp-rtl.md.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

use work.scomp_pkg.all;
use work.mif_pkg.all;

entity scomp is
  generic (
    MEM_INIT_FILE : string  := "";     -- Quartus .mif; "" = all zeros
    WAVE_STATE    : boolean := true    -- simulation: keep the state signal for waveforms
  );
  port (
    clk_i      : in    std_logic;
    rstn_i     : in    std_logic;                     -- active-low synchronous reset (KEY0)
    io_addr_o  : out   std_logic_vector(7 downto 0);  -- IR[7:0]
    io_data_io : inout std_logic_vector(15 downto 0); -- tri-state; the board adds the pull-down
    io_cycle_o : out   std_logic;                     -- IO strobe, one clock
    io_write_o : out   std_logic;                     -- high for OUT
    pc_o       : out   std_logic_vector(9 downto 0);
    ac_o       : out   std_logic_vector(15 downto 0);
    ir_o       : out   std_logic_vector(15 downto 0);
    fetch_o    : out   std_logic;                     -- high during each FETCH clock
    halt_o     : out   std_logic;                     -- set once a JUMP to its own address has executed; cleared by reset
    dbg_addr_i : in    std_logic_vector(9 downto 0);  -- memory peek (test bench)
    dbg_data_o : out   std_logic_vector(15 downto 0)  -- M[dbg_addr_i]
  );
end entity scomp;

architecture rtl of scomp is
  -- One state per clock of an instruction: FETCH, DECODE, then the execute
  -- states (EX_<op>, EX_<op>2 ...) that give each instruction its clock count.
  type state_t is (
    FETCH, DECODE,
    EX_LOAD, EX_STORE, EX_STORE2, EX_ADD, EX_SUB, EX_JUMP, EX_JNEG, EX_JPOS, EX_JZERO,
    EX_AND, EX_OR, EX_XOR, EX_SHIFT, EX_ADDI, EX_ILOAD, EX_ILOAD2,
    EX_ISTORE, EX_ISTORE2, EX_ISTORE3, EX_CALL, EX_RETURN, EX_IN, EX_OUT, EX_OUT2,
    EX_LOADI, EX_MULT, EX_MLO, EX_MHI, EX_DIV, EX_REM, EX_SHIFT2, EX_SHIFT3
  );

  constant WORD_MAX_c : natural := 2 ** 16 - 1;
  subtype word_t is natural range 0 to WORD_MAX_c;
  subtype addr_t is natural range 0 to MEM_WORDS_c - 1;
  type mem_t is array (addr_t) of word_t;
  type stack_t is array (0 to STACK_DEPTH_c - 1) of addr_t;

  impure function mem_init return mem_t is
    constant words_c : mif_words_t(0 to MEM_WORDS_c - 1) := mif_read(MEM_INIT_FILE, MEM_WORDS_c, 16);
    variable mem_v   : mem_t;
  begin
    for a in addr_t loop
      mem_v(a) := words_c(a);
    end loop;
    return mem_v;
  end function mem_init;

  -- Conversions between words and bits, by table look-up (word to bits) and loops over
  -- the bits (bits to word, AND/OR/XOR): numeric_std's to_unsigned, to_integer, to_x01
  -- and is_x cost several times more in GHDL, and SCOMP converts at every port update
  -- and IN (callgrind: a 16-bit to_unsigned about 700 instructions, a look-up about 60).
  type pow2_t is array (0 to 15) of positive;
  constant POW2_c : pow2_t := (1, 2, 4, 8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096,
                               8192, 16384, 32768);

  -- the value of a descending bit vector of at most 16 bits, 'L'/'H' read as 0/1 (as
  -- to_x01 does); -1 when a bit is a metavalue
  function bits_value(v : std_logic_vector) return integer is
    variable n_v : natural range 0 to WORD_MAX_c := 0;
  begin
    for i in v'range loop
      case v(i) is
        when '0' | 'L' => n_v := 2 * n_v;
        when '1' | 'H' => n_v := 2 * n_v + 1;
        when others    => return -1;
      end case;
    end loop;
    return n_v;
  end function bits_value;

  -- an address port as an index; 0 while it holds a metavalue (no warning)
  function to_addr(v : std_logic_vector) return addr_t is
    variable n_v : integer;
  begin
    n_v := bits_value(v);
    if n_v < 0 then
      return 0;
    end if;
    return n_v;
  end function to_addr;

  -- the bits of every byte value, for words and addresses as bits by table look-up
  subtype byte_bits_t is std_logic_vector(7 downto 0);
  type byte_table_t is array (0 to 255) of byte_bits_t;
  function byte_table return byte_table_t is
    variable t_v : byte_table_t;
  begin
    for n in t_v'range loop
      t_v(n) := std_logic_vector(to_unsigned(n, 8));
    end loop;
    return t_v;
  end function byte_table;
  constant BYTES_c : byte_table_t := byte_table;

  subtype word_bits_t is std_logic_vector(15 downto 0);
  function to_word(v : word_t) return word_bits_t is
    variable w_v : word_bits_t;
  begin
    w_v(15 downto 8) := BYTES_c(v / 256);
    w_v(7 downto 0)  := BYTES_c(v mod 256);
    return w_v;
  end function to_word;

  subtype addr_bits_t is std_logic_vector(9 downto 0);
  function to_addr_bits(v : addr_t) return addr_bits_t is
    variable a_v : addr_bits_t;
  begin
    a_v(9 downto 8) := BYTES_c(v / 256)(1 downto 0);
    a_v(7 downto 0) := BYTES_c(v mod 256);
    return a_v;
  end function to_addr_bits;

  -- bitwise AND / OR / XOR of two words, bit by bit from the top
  type logic_op_t is (OP_AND, OP_OR, OP_XOR);
  function logic16(a, b : word_t; op : logic_op_t) return word_t is
    variable a_v : natural := a;
    variable b_v : natural := b;
    variable r_v : natural := 0;
    variable x_v, y_v : boolean;
  begin
    for i in 15 downto 0 loop
      x_v := a_v >= POW2_c(i);
      if x_v then
        a_v := a_v - POW2_c(i);
      end if;
      y_v := b_v >= POW2_c(i);
      if y_v then
        b_v := b_v - POW2_c(i);
      end if;
      case op is
        when OP_AND => if x_v and y_v then r_v := r_v + POW2_c(i); end if;
        when OP_OR  => if x_v or y_v then r_v := r_v + POW2_c(i); end if;
        when OP_XOR => if x_v /= y_v then r_v := r_v + POW2_c(i); end if;
      end case;
    end loop;
    return r_v;
  end function logic16;

  signal mem : mem_t := mem_init;
  -- the state, for waveforms only, as its position in state_t (0 FETCH, 1 DECODE,
  -- 2 EX_LOAD ... 33 EX_SHIFT3): GHDL's VCD writer skips enumeration signals
  -- ("state is not handled"). A scalar event every clock: about 5 % of a board
  -- simulation's instructions (callgrind), so WAVE_STATE = false leaves it at 0
  -- (the co-simulation does when it dumps no waves).
  signal state : natural range 0 to state_t'pos(state_t'high) := 0;

  -- Operands of the LPM stand-ins. They are loaded only in the DECODE clock of
  -- an instruction that uses the unit, so the units stay idle otherwise.
  signal mult_a, mult_b     : std_logic_vector(15 downto 0) := (others => '0');
  signal mult_product       : std_logic_vector(31 downto 0);
  signal div_numer          : std_logic_vector(15 downto 0) := (others => '0');
  signal div_denom          : std_logic_vector(15 downto 0) := (others => '1');
  signal div_quotient       : std_logic_vector(15 downto 0);
  signal div_remain         : std_logic_vector(15 downto 0);
  signal shift_data         : std_logic_vector(15 downto 0) := (others => '0');  -- SHIFT, SHIFT2
  signal shift_distance     : std_logic_vector(3 downto 0) := (others => '0');
  signal shift_direction    : std_logic := '0';
  signal shift_result       : std_logic_vector(15 downto 0);
  signal rotate_data        : std_logic_vector(15 downto 0) := (others => '0');  -- SHIFT3
  signal rotate_distance    : std_logic_vector(3 downto 0) := (others => '0');
  signal rotate_direction   : std_logic := '0';
  signal rotate_result      : std_logic_vector(15 downto 0);
begin

  multiplier : entity work.lpm_mult16
    port map (dataa_i => mult_a, datab_i => mult_b, result_o => mult_product);

  divider : entity work.lpm_divide16
    port map (numer_i => div_numer, denom_i => div_denom,
              quotient_o => div_quotient, remain_o => div_remain);

  shifter : entity work.lpm_clshift16
    generic map (SHIFTTYPE => "LOGICAL")
    port map (data_i => shift_data, distance_i => shift_distance,
              direction_i => shift_direction, result_o => shift_result);

  rotator : entity work.lpm_clshift16
    generic map (SHIFTTYPE => "ROTATE")
    port map (data_i => rotate_data, distance_i => rotate_distance,
              direction_i => rotate_direction, result_o => rotate_result);

  -- memory peek for test benches (asynchronous read)
  dbg_data_o <= to_word(mem(to_addr(dbg_addr_i)));

  -- The whole CPU: one clocked process. Registers are variables; each output
  -- port is assigned only when its value changes (GHDL's speed is the
  -- co-simulation's speed).
  cpu : process (clk_i)
    variable started_v  : boolean := false;  -- the outputs have been driven once
    variable in_reset_v : boolean := false;  -- the reset work is done, waiting for rstn_i
    variable state_v    : state_t := FETCH;
    variable pc_v       : addr_t := 0;
    variable ir_v       : word_t := 0;
    variable ac_v       : word_t := 0;
    variable mdr_v      : word_t := 0;
    variable lo_v       : word_t := 0;
    variable hi_v       : word_t := 0;
    variable remai_v    : word_t := 0;
    variable opcode_v   : opcode_t := 0;        -- IR[15:10]
    variable operand_v  : addr_t := 0;          -- IR[9:0]
    variable ptr_v      : addr_t := 0;          -- ISTORE's pointer
    variable io_addr_v  : natural range 0 to 255 := 0;
    variable halt_v     : boolean := false;
    -- return stack: a circular buffer holding depth_v entries, the top at top_v;
    -- a push onto a full stack overwrites the oldest entry
    variable stack_v    : stack_t := (others => 0);
    variable top_v      : natural range 0 to STACK_DEPTH_c - 1 := 0;
    variable depth_v    : natural range 0 to STACK_DEPTH_c := 0;

    variable bits_v : word_bits_t;
    procedure set_ac(v : word_t) is
    begin
      if v /= ac_v then
        ac_v := v;
        bits_v(15 downto 8) := BYTES_c(v / 256);
        bits_v(7 downto 0)  := BYTES_c(v mod 256);
        ac_o <= bits_v;
      end if;
    end procedure set_ac;

    procedure set_pc(v : addr_t) is
    begin
      if v /= pc_v then
        pc_v := v;
        bits_v(9 downto 8) := BYTES_c(v / 256)(1 downto 0);
        bits_v(7 downto 0) := BYTES_c(v mod 256);
        pc_o <= bits_v(9 downto 0);
      end if;
    end procedure set_pc;

    procedure set_ir(v : word_t) is
    begin
      if v /= ir_v then
        ir_v := v;
        bits_v(15 downto 8) := BYTES_c(v / 256);
        bits_v(7 downto 0)  := BYTES_c(v mod 256);
        ir_o <= bits_v;
      end if;
    end procedure set_ir;

    procedure goto_fetch is
    begin
      state_v := FETCH;
      fetch_o <= '1';
    end procedure goto_fetch;

    procedure push(v : addr_t) is
    begin
      top_v := (top_v + 1) mod STACK_DEPTH_c;
      stack_v(top_v) := v;
      if depth_v < STACK_DEPTH_c then
        depth_v := depth_v + 1;
      end if;
    end procedure push;

    procedure pop(v : out addr_t) is
    begin
      if depth_v = 0 then
        v := 0;
      else
        v := stack_v(top_v);
        top_v := (top_v + STACK_DEPTH_c - 1) mod STACK_DEPTH_c;
        depth_v := depth_v - 1;
      end if;
    end procedure pop;

    -- AC plus a signed amount, modulo 2^16
    function add16(a : word_t; b : integer) return word_t is
      variable s : integer;
    begin
      s := a + b;
      if s > WORD_MAX_c then
        return s - WORD_MAX_c - 1;
      elsif s < 0 then
        return s + WORD_MAX_c + 1;
      end if;
      return s;
    end function add16;

    -- sign_extend(IR[9:0]) as a signed integer
    function imm10(v : addr_t) return integer is
    begin
      if v >= 512 then
        return v - 1024;
      end if;
      return v;
    end function imm10;

    variable next_pc_v : addr_t;
    variable in_v      : integer range -1 to WORD_MAX_c;
  begin
    if rising_edge(clk_i) then
      if not started_v then                    -- drive every output once
        started_v := true;
        pc_o       <= to_addr_bits(pc_v);
        ac_o       <= to_word(ac_v);
        ir_o       <= to_word(ir_v);
        io_addr_o  <= BYTES_c(io_addr_v);
        io_data_io <= (others => 'Z');
        io_cycle_o <= '0';
        io_write_o <= '0';
        fetch_o    <= '1';
        halt_o     <= '0';
      end if;

      if rstn_i = '0' then
        if not in_reset_v then                 -- the reset work, once per reset
          in_reset_v := true;
          set_pc(0);
          set_ac(0);
          set_ir(0);
          mdr_v   := 0;
          lo_v    := 0;
          hi_v    := 0;
          remai_v := 0;
          depth_v := 0;
          top_v   := 0;
          if halt_v then
            halt_v := false;
            halt_o <= '0';
          end if;
          io_data_io <= (others => 'Z');
          io_cycle_o <= '0';
          io_write_o <= '0';
          goto_fetch;
        end if;
      else
        in_reset_v := false;
        case state_v is
          when FETCH =>
            set_ir(mem(pc_v));
            opcode_v  := ir_v / 1024;
            operand_v := ir_v mod 1024;
            if pc_v = MEM_WORDS_c - 1 then
              set_pc(0);
            else
              set_pc(pc_v + 1);
            end if;
            if (opcode_v = OP_IN_c or opcode_v = OP_OUT_c) and io_addr_v /= operand_v mod 256 then
              io_addr_v := operand_v mod 256;   -- follows IR[7:0] for IN and OUT only
              io_addr_o <= BYTES_c(io_addr_v);
            end if;
            fetch_o <= '0';
            state_v := DECODE;

          when DECODE =>
            mdr_v := mem(operand_v);
            case opcode_v is
              when OP_LOAD_c   => state_v := EX_LOAD;
              when OP_STORE_c  => state_v := EX_STORE;
              when OP_ADD_c    => state_v := EX_ADD;
              when OP_SUB_c    => state_v := EX_SUB;
              when OP_JUMP_c   => state_v := EX_JUMP;
              when OP_JNEG_c   => state_v := EX_JNEG;
              when OP_JPOS_c   => state_v := EX_JPOS;
              when OP_JZERO_c  => state_v := EX_JZERO;
              when OP_AND_c    => state_v := EX_AND;
              when OP_OR_c     => state_v := EX_OR;
              when OP_XOR_c    => state_v := EX_XOR;
              when OP_SHIFT_c  =>                -- IR[4] = 1: right
                shift_data      <= to_word(ac_v);
                shift_distance  <= std_logic_vector(to_unsigned(operand_v mod 16, 4));
                shift_direction <= '1' when (operand_v / 16) mod 2 = 1 else '0';
                state_v := EX_SHIFT;
              when OP_ADDI_c   => state_v := EX_ADDI;
              when OP_ILOAD_c  => state_v := EX_ILOAD;
              when OP_ISTORE_c => state_v := EX_ISTORE;
              when OP_CALL_c   => state_v := EX_CALL;
              when OP_RETURN_c => state_v := EX_RETURN;
              when OP_IN_c     =>
                io_cycle_o <= '1';
                state_v := EX_IN;
              when OP_OUT_c    =>
                io_data_io <= to_word(ac_v);
                io_cycle_o <= '1';
                io_write_o <= '1';
                state_v := EX_OUT;
              when OP_LOADI_c  => state_v := EX_LOADI;
              when OP_MULT_c   =>
                mult_a <= to_word(ac_v);
                mult_b <= to_word(mdr_v);
                state_v := EX_MULT;
              when OP_MLO_c    => state_v := EX_MLO;
              when OP_MHI_c    => state_v := EX_MHI;
              when OP_DIV_c    =>
                div_numer <= to_word(ac_v);
                div_denom <= to_word(mdr_v);
                state_v := EX_DIV;
              when OP_REM_c    => state_v := EX_REM;
              when OP_SHIFT2_c =>                -- M[x][4] = 0: right
                shift_data      <= to_word(ac_v);
                shift_distance  <= std_logic_vector(to_unsigned(mdr_v mod 16, 4));
                shift_direction <= '0' when (mdr_v / 16) mod 2 = 1 else '1';
                state_v := EX_SHIFT2;
              when OP_SHIFT3_c =>
                rotate_data      <= to_word(ac_v);
                rotate_distance  <= std_logic_vector(to_unsigned(mdr_v mod 16, 4));
                rotate_direction <= '0' when (mdr_v / 16) mod 2 = 1 else '1';
                state_v := EX_SHIFT3;
              when others      =>                -- NOP and the reserved codes
                goto_fetch;
            end case;

          when EX_LOAD =>
            set_ac(mdr_v);
            goto_fetch;
          when EX_STORE =>
            mem(operand_v) <= ac_v;
            state_v := EX_STORE2;
          when EX_STORE2 =>
            goto_fetch;
          when EX_ADD =>
            set_ac(add16(ac_v, mdr_v));
            goto_fetch;
          when EX_SUB =>
            set_ac(add16(ac_v, -mdr_v));
            goto_fetch;
          when EX_JUMP =>
            if pc_v = 0 then                     -- the address of this JUMP
              next_pc_v := MEM_WORDS_c - 1;
            else
              next_pc_v := pc_v - 1;
            end if;
            if operand_v = next_pc_v and not halt_v then
              halt_v := true;
              halt_o <= '1';
            end if;
            set_pc(operand_v);
            goto_fetch;
          when EX_JNEG =>
            if ac_v > 2 ** 15 - 1 then
              set_pc(operand_v);
            end if;
            goto_fetch;
          when EX_JPOS =>
            if ac_v /= 0 and ac_v < 2 ** 15 then
              set_pc(operand_v);
            end if;
            goto_fetch;
          when EX_JZERO =>
            if ac_v = 0 then
              set_pc(operand_v);
            end if;
            goto_fetch;
          when EX_AND =>
            set_ac(logic16(ac_v, mdr_v, OP_AND));
            goto_fetch;
          when EX_OR =>
            set_ac(logic16(ac_v, mdr_v, OP_OR));
            goto_fetch;
          when EX_XOR =>
            set_ac(logic16(ac_v, mdr_v, OP_XOR));
            goto_fetch;
          when EX_SHIFT | EX_SHIFT2 =>
            set_ac(to_integer(unsigned(shift_result)));
            goto_fetch;
          when EX_SHIFT3 =>
            set_ac(to_integer(unsigned(rotate_result)));
            goto_fetch;
          when EX_ADDI =>
            set_ac(add16(ac_v, imm10(operand_v)));
            goto_fetch;
          when EX_LOADI =>
            set_ac(add16(0, imm10(operand_v)));
            goto_fetch;
          when EX_ILOAD =>
            mdr_v := mem(mdr_v mod MEM_WORDS_c);
            state_v := EX_ILOAD2;
          when EX_ILOAD2 =>
            set_ac(mdr_v);
            goto_fetch;
          when EX_ISTORE =>
            ptr_v := mdr_v mod MEM_WORDS_c;
            state_v := EX_ISTORE2;
          when EX_ISTORE2 =>
            mem(ptr_v) <= ac_v;
            state_v := EX_ISTORE3;
          when EX_ISTORE3 =>
            goto_fetch;
          when EX_CALL =>
            push(pc_v);
            set_pc(operand_v);
            goto_fetch;
          when EX_RETURN =>
            pop(next_pc_v);
            set_pc(next_pc_v);
            goto_fetch;
          when EX_IN =>                          -- the strobe clock: the device drives the bus
            in_v := bits_value(io_data_io);    -- 'L'/'H' (the pull-down) read as 0/1
            assert in_v >= 0
              report "scomp: IN from IO address " & integer'image(io_addr_v)
                     & " read a metavalue (bus contention?); AC gets 0"
              severity warning;
            set_ac(maximum(in_v, 0));
            io_cycle_o <= '0';
            goto_fetch;
          when EX_OUT =>                         -- the strobe clock: the device latches
            io_cycle_o <= '0';
            state_v := EX_OUT2;
          when EX_OUT2 =>
            io_data_io <= (others => 'Z');
            io_write_o <= '0';
            goto_fetch;
          when EX_MULT =>
            lo_v := to_integer(unsigned(mult_product(15 downto 0)));
            hi_v := to_integer(unsigned(mult_product(31 downto 16)));
            goto_fetch;
          when EX_MLO =>
            set_ac(lo_v);
            goto_fetch;
          when EX_MHI =>
            set_ac(hi_v);
            goto_fetch;
          when EX_DIV =>
            set_ac(to_integer(unsigned(div_quotient)));
            remai_v := to_integer(unsigned(div_remain));
            goto_fetch;
          when EX_REM =>
            set_ac(remai_v);
            goto_fetch;
        end case;
      end if;
      if WAVE_STATE then
        state <= state_t'pos(state_v);
      end if;
    end if;
  end process cpu;

end architecture rtl;
