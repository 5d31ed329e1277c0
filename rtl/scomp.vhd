-- scomp: the SCOMP 16-bit accumulator CPU exactly as built in Fall 2011 (ECE 2031 DE2bot),
-- with its synchronous 1024 x 16 RAM, 8-entry shift-register stack and IO bus. Spec: docs/isa.md.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

use work.scomp_pkg.all;

entity scomp is
  generic (
    MEM_INIT_FILE : string  := "";     -- Quartus .mif for the RAM; "" = all zeros
    WAVE_STATE    : boolean := true    -- keep the state_pos signal (waveforms); false: constant 0
  );
  port (
    clk_i      : in  std_logic;
    rstn_i     : in  std_logic;                                       -- synchronous, active low (KEY0)
    io_addr_o  : out std_logic_vector(7 downto 0)  := (others => '0'); -- IR[7:0] of the last IN/OUT
    io_data_o  : out std_logic_vector(15 downto 0) := (others => '0'); -- AC in an OUT's 3rd and 4th clocks, else 0
    io_data_i  : in  std_logic_vector(15 downto 0);                   -- the devices' read mux (OR of enabled drivers)
    io_cycle_o : out std_logic := '0';                                -- IN: its 3rd clock; OUT: its 4th clock
    io_write_o : out std_logic := '0';                                -- OUT: its 4th clock only
    pc_o       : out std_logic_vector(9 downto 0)  := (others => '0');
    ac_o       : out std_logic_vector(15 downto 0) := (others => '0');
    ir_o       : out std_logic_vector(15 downto 0) := (others => '0');
    fetch_o    : out std_logic := '0';                                -- high during each FETCH clock
    halt_o     : out std_logic := '0';                                -- a JUMP to its own address executed (until reset)
    dbg_clk_i  : in  std_logic;                                       -- RAM port B (read only, test benches)
    dbg_addr_i : in  std_logic_vector(9 downto 0);
    dbg_data_o : out std_logic_vector(15 downto 0)                    -- M[dbg_addr_i], registered on dbg_clk_i
  );
end entity scomp;

architecture rtl of scomp is
  -- One state per clock: RESET, FETCH, DECODE, then the execute states that
  -- give each instruction its clock count (scomp_pkg.CLOCKS_c).
  type state_t is (
    RESET, FETCH, DECODE,
    EX_LOAD, EX_STORE, EX_STORE2, EX_ADD, EX_SUB, EX_JUMP, EX_JNEG, EX_JPOS, EX_JZERO,
    EX_AND, EX_OR, EX_XOR, EX_SHIFT, EX_ADDI, EX_ILOAD, EX_ILOAD2,
    EX_ISTORE, EX_ISTORE2, EX_ISTORE3, EX_CALL, EX_RETURN, EX_IN, EX_OUT, EX_OUT2,
    EX_LOADX, EX_LOADY, EX_STOREX, EX_STOREY, EX_INCX, EX_INCY,
    EX_MULT, EX_MLO, EX_MHI, EX_SHIFT2, EX_DIV, EX_DREM, EX_SHIFT3
  );

  subtype word_t is std_logic_vector(15 downto 0);
  subtype addr_t is std_logic_vector(9 downto 0);
  type stack_t is array (0 to STACK_DEPTH_c - 1) of addr_t;

  -- a word with every bit other than '1' as '0' (IN of an undriven bus reads 0;
  -- in hardware a plain wire)
  function clean(v : word_t) return word_t is
    variable r_v : word_t;
  begin
    for i in v'range loop
      if v(i) = '1' then
        r_v(i) := '1';
      else
        r_v(i) := '0';
      end if;
    end loop;
    return r_v;
  end function clean;

  function bit_of(b : boolean) return std_logic is
  begin
    if b then
      return '1';
    end if;
    return '0';
  end function bit_of;

  -- the state, for waveforms only, as its position in state_t (GHDL's VCD
  -- writer skips enumeration signals); 0 when WAVE_STATE is false
  signal state_pos : natural range 0 to state_t'pos(state_t'high) := 0;

  -- The programmer's registers are signals (they show in every waveform): AC, PC and IR
  -- are the output ports ac_o, pc_o, ir_o themselves (one signal each: a copy would cost
  -- GHDL a second transaction per load); MAR is the RAM's address, MDR its output.
  alias ac : word_t is ac_o;
  alias pc : addr_t is pc_o;
  alias ir : word_t is ir_o;

  -- RAM port A (MAR). The address is PC in FETCH (PC itself, while fetch_o is high:
  -- no copy of it to load at every jump), the fetched word's IR[9:0] in DECODE
  -- (straight from the RAM output), the pointer read in ILOAD's first execute clock,
  -- and otherwise the registered address (IR[9:0] from DECODE, ISTORE's pointer).
  signal mar           : std_logic_vector(9 downto 0);
  signal ram_addr_reg  : std_logic_vector(9 downto 0) := (others => '0');
  signal addr_from_mdr : std_logic := '0';           -- address = RAM output (DECODE, EX_ILOAD)
  signal mw            : std_logic := '0';           -- the memory-write flag (write at the end of this clock)
  -- The write data is AC itself: STORE and ISTORE leave AC as it was in DECODE until
  -- after their write (a reset at the write's edge clears AC after the RAM took it).
  signal mdr           : std_logic_vector(15 downto 0);  -- the RAM output: M[address at the last edge]

  -- LPM units. Operand A is AC, loaded into lpm_a in DECODE of SHIFT, SHIFT2, SHIFT3,
  -- MULT and DIV (one register for all five: one instruction runs at a time, and idle
  -- units keep still while other instructions change AC); operand B is the RAM output
  -- (MDR) in the execute clock of SHIFT2, SHIFT3, MULT and DIV, passed as lpm_b only
  -- while lpm_sel is high (operand isolation: x"0000" in the other clocks). The
  -- product and the shifts have one reader each (a load in their execute state), so
  -- the Verilator model forms them only there; the divider's quotient and remainder
  -- share its division, which that model evaluates at every clock.
  signal lpm_sel         : std_logic := '0';  -- the 3rd clock of SHIFT2, SHIFT3, MULT, DIV
  signal lpm_a           : std_logic_vector(15 downto 0) := (others => '0');
  signal lpm_b           : std_logic_vector(15 downto 0);  -- MDR or 0
  signal mult_product    : std_logic_vector(31 downto 0);
  signal div_quotient    : std_logic_vector(15 downto 0);
  signal div_remain      : std_logic_vector(15 downto 0);
  signal shift_distance  : std_logic_vector(3 downto 0) := (others => '0');  -- SHIFT: IR[3:0]
  signal shift_direction : std_logic := '0';                                 -- SHIFT: IR[4]
  signal shift_result    : std_logic_vector(15 downto 0);
  signal shift2_result   : std_logic_vector(15 downto 0);
  signal rotate_result   : std_logic_vector(15 downto 0);
  signal lpm_b_direction : std_logic;  -- SHIFT2/SHIFT3: M[x][4] = 0 right (LPM '1')
begin

  memory : entity work.scomp_ram
    generic map (MEM_INIT_FILE => MEM_INIT_FILE)
    port map (clk_i => clk_i, addr_i => mar, we_i => mw, wdata_i => ac, rdata_o => mdr,
              dbg_clk_i => dbg_clk_i, dbg_addr_i => dbg_addr_i, dbg_data_o => dbg_data_o);

  mar <= pc when fetch_o = '1' else mdr(9 downto 0) when addr_from_mdr = '1' else ram_addr_reg;

  -- the units' MDR operand, x"0000" outside their instructions' 3rd clock
  lpm_b <= mdr when lpm_sel = '1' else (others => '0');
  lpm_b_direction <= not lpm_b(4);

  multiplier : entity work.lpm_mult16
    port map (dataa_i => lpm_a, datab_i => lpm_b, result_o => mult_product);

  divider : entity work.lpm_divide16
    port map (numer_i => lpm_a, denom_i => lpm_b, quotient_o => div_quotient, remain_o => div_remain);

  -- SHIFT: by IR[3:0], IR[4] = 1 right (the LPM's direction '1' = right)
  shifter : entity work.lpm_clshift16
    generic map (SHIFTTYPE => "LOGICAL")
    port map (data_i => lpm_a, distance_i => shift_distance,
              direction_i => shift_direction, result_o => shift_result);

  -- SHIFT2: by M[x][3:0], M[x][4] = 0 right
  shifter2 : entity work.lpm_clshift16
    generic map (SHIFTTYPE => "LOGICAL")
    port map (data_i => lpm_a, distance_i => lpm_b(3 downto 0),
              direction_i => lpm_b_direction, result_o => shift2_result);

  -- SHIFT3: rotate by M[x][3:0], M[x][4] = 0 right
  rotator : entity work.lpm_clshift16
    generic map (SHIFTTYPE => "ROTATE")
    port map (data_i => lpm_a, distance_i => lpm_b(3 downto 0),
              direction_i => lpm_b_direction, result_o => rotate_result);

  -- The CPU: one clocked process. AC, PC and IR are signals (above; each is read only
  -- in clocks after the one that loads it), the other registers variables; the ports
  -- and the signals to the RAM and the LPM units are registers loaded where they
  -- change, except the flags that follow the state (at the end: from the next state).
  -- The words are vectors (numeric_std arithmetic where they add): in
  -- synthesis plain registers and adders, in GHDL no conversion on a load or a move.
  cpu : process (clk_i)
    variable state_v   : state_t := RESET;
    variable inst_addr_v : addr_t := (others => '0'); -- the address of the instruction in DECODE/execute
    variable pc_n_v    : natural range 0 to MEM_WORDS_c - 1 := 0;  -- PC as a number (FETCH counts it)
    variable xreg_v    : word_t := (others => '0');
    variable yreg_v    : word_t := (others => '0');
    -- MULT's product {HI,LO}: one 32-bit register (HI = 31..16, LO = 15..0), so the
    -- product has one reader and the Verilator model forms it only in EX_MULT
    variable hilo_v    : std_logic_vector(31 downto 0) := (others => '0');
    variable remai_v   : word_t := (others => '0');
    variable opcode_v  : opcode_t := 0;             -- IR[15:10], decoded in DECODE
    variable on_v      : boolean;                   -- a flag that follows the state (at the end)
    -- the return stack: a shift register, (0) the top; 0 at configuration, not reset
    variable stack_v   : stack_t := (others => (others => '0'));

    procedure set_ac(v : word_t) is
    begin
      ac <= v;
    end procedure set_ac;

    procedure set_pc(a : addr_t) is
    begin
      pc <= a;
      pc_n_v := to_integer(unsigned(a));
    end procedure set_pc;

    -- the next clock is a FETCH: the RAM reads M[PC] (PC as it is: no jump here)
    procedure goto_fetch is
    begin
      state_v := FETCH;
    end procedure goto_fetch;

    -- a jump (JUMP, a taken JNEG/JPOS/JZERO, CALL, RETURN, reset): PC <- a, and the
    -- next clock is a FETCH of M[a]
    procedure jump_fetch(a : addr_t) is
    begin
      set_pc(a);
      state_v := FETCH;
    end procedure jump_fetch;

    -- a + b modulo 2^16
    function add16(a, b : word_t) return word_t is
    begin
      return std_logic_vector(unsigned(a) + unsigned(b));
    end function add16;

  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        -- held in RESET: PC and AC cleared, the IO strobes and the memory-write flag
        -- dropped (they follow the state: below)
        state_v := RESET;
        set_pc((others => '0'));
        set_ac(x"0000");
        io_data_o  <= (others => '0');
        if halt_o = '1' then
          halt_o <= '0';
        end if;
      else
        case state_v is
          when RESET =>                        -- one clock after rstn_i rises
            set_ac(x"0000");
            jump_fetch((others => '0'));

          when FETCH =>                        -- the RAM reads M[PC]
            inst_addr_v := pc;
            if pc_n_v = MEM_WORDS_c - 1 then
              pc_n_v := 0;
            else
              pc_n_v := pc_n_v + 1;
            end if;
            pc <= std_logic_vector(to_unsigned(pc_n_v, 10));
            state_v := DECODE;                 -- it reads M[IR[9:0]] of the fetched word

          when DECODE =>                       -- mdr = the instruction; the RAM reads M[IR[9:0]]
            ir <= mdr;
            opcode_v := to_integer(unsigned(mdr(15 downto 10)));
            ram_addr_reg <= mdr(9 downto 0);
            case opcode_v is
              when OP_LOAD_c | OP_LOADI_c => state_v := EX_LOAD;   -- LOADI = LOAD (2011)
              when OP_STORE_c  => state_v := EX_STORE;  -- M[x] <- AC at the end of the 3rd clock
              when OP_ADD_c    => state_v := EX_ADD;
              when OP_SUB_c    => state_v := EX_SUB;
              when OP_JUMP_c   => state_v := EX_JUMP;
              when OP_JNEG_c   => state_v := EX_JNEG;
              when OP_JPOS_c   => state_v := EX_JPOS;
              when OP_JZERO_c  => state_v := EX_JZERO;
              when OP_AND_c    => state_v := EX_AND;
              when OP_OR_c     => state_v := EX_OR;
              when OP_XOR_c    => state_v := EX_XOR;
              when OP_SHIFT_c  =>
                lpm_a <= ac;
                shift_distance  <= mdr(3 downto 0);
                shift_direction <= mdr(4);      -- IR[4] = 1: right
                state_v := EX_SHIFT;
              when OP_ADDI_c   => state_v := EX_ADDI;
              when OP_ILOAD_c  => state_v := EX_ILOAD;  -- it reads M[M[x][9:0]]
              when OP_ISTORE_c => state_v := EX_ISTORE;
              when OP_CALL_c   => state_v := EX_CALL;
              when OP_RETURN_c => state_v := EX_RETURN;
              when OP_IN_c     =>
                io_addr_o  <= mdr(7 downto 0);
                state_v := EX_IN;              -- the strobe: the 3rd clock
              when OP_OUT_c    =>
                io_addr_o <= mdr(7 downto 0);
                io_data_o <= ac;             -- the 3rd and 4th clocks
                state_v := EX_OUT;
              when OP_LOADX_c  => state_v := EX_LOADX;
              when OP_LOADY_c  => state_v := EX_LOADY;
              when OP_STOREX_c => state_v := EX_STOREX;
              when OP_STOREY_c => state_v := EX_STOREY;
              when OP_INCX_c   => state_v := EX_INCX;
              when OP_INCY_c   => state_v := EX_INCY;
              when OP_MULT_c   =>
                lpm_a <= ac;
                state_v := EX_MULT;
              when OP_MLO_c    => state_v := EX_MLO;
              when OP_MHI_c    => state_v := EX_MHI;
              when OP_SHIFT2_c =>
                lpm_a <= ac;
                state_v := EX_SHIFT2;
              when OP_DIV_c    =>
                lpm_a <= ac;
                state_v := EX_DIV;
              when OP_DREM_c   => state_v := EX_DREM;
              when OP_SHIFT3_c =>
                lpm_a <= ac;
                state_v := EX_SHIFT3;
              when others      =>              -- NOP and the reserved codes: 2 clocks
                goto_fetch;
            end case;

          -- the execute states: mdr = M[IR[9:0]] in the first one
          when EX_LOAD =>
            set_ac(mdr);
            goto_fetch;
          when EX_STORE =>
            state_v := EX_STORE2;
          when EX_STORE2 =>
            goto_fetch;
          when EX_ADD =>
            set_ac(add16(ac, mdr));
            goto_fetch;
          when EX_SUB =>
            set_ac(std_logic_vector(unsigned(ac) - unsigned(mdr)));
            goto_fetch;
          when EX_JUMP =>
            if ir(9 downto 0) = inst_addr_v and halt_o = '0' then
              halt_o <= '1';                   -- a JUMP to its own address
            end if;
            jump_fetch(ir(9 downto 0));
          when EX_JNEG =>
            if ac(15) = '1' then
              jump_fetch(ir(9 downto 0));
            else
              goto_fetch;
            end if;
          when EX_JPOS =>
            if ac(15) = '0' and ac /= x"0000" then
              jump_fetch(ir(9 downto 0));
            else
              goto_fetch;
            end if;
          when EX_JZERO =>
            if ac = x"0000" then
              jump_fetch(ir(9 downto 0));
            else
              goto_fetch;
            end if;
          when EX_AND =>
            set_ac(ac and mdr);
            goto_fetch;
          when EX_OR =>
            set_ac(ac or mdr);
            goto_fetch;
          when EX_XOR =>
            set_ac(ac xor mdr);
            goto_fetch;
          when EX_SHIFT =>
            set_ac(shift_result);
            goto_fetch;
          when EX_SHIFT2 =>
            set_ac(shift2_result);
            goto_fetch;
          when EX_SHIFT3 =>
            set_ac(rotate_result);
            goto_fetch;
          when EX_ADDI =>                      -- AC + sign_extend(IR[9:0])
            set_ac(add16(ac, (15 downto 10 => ir(9)) & ir(9 downto 0)));
            goto_fetch;
          when EX_ILOAD =>                     -- mdr = the pointer; the RAM reads M[pointer]
            state_v := EX_ILOAD2;
          when EX_ILOAD2 =>
            set_ac(mdr);
            goto_fetch;
          when EX_ISTORE =>                    -- mdr = the pointer
            ram_addr_reg <= mdr(9 downto 0);
            state_v := EX_ISTORE2;             -- M[pointer] <- AC at the end of the 4th clock
          when EX_ISTORE2 =>
            state_v := EX_ISTORE3;
          when EX_ISTORE3 =>
            goto_fetch;
          when EX_CALL =>                      -- shift down, the oldest entry falls off
            stack_v := pc & stack_v(0 to STACK_DEPTH_c - 2);
            jump_fetch(ir(9 downto 0));
          when EX_RETURN =>                    -- shift up, the bottom entry is kept
            jump_fetch(stack_v(0));
            stack_v := stack_v(1 to STACK_DEPTH_c - 1) & stack_v(STACK_DEPTH_c - 1);
          when EX_IN =>                        -- the strobe clock: AC takes the bus at its end
            -- pragma translate_off
            -- simulation only (ghdl --synth skips it): a device driving X or U is a bug the
            -- hardware's plain wires would hide; stop, naming the bus, the address and the time
            assert not is_x(io_data_i)
              report "scomp: io_data_i = " & to_string(io_data_i) & " at " & integer'image(now / 1 ns) & " ns"
                     & " (IN from 0x" & to_hstring(io_addr_o) & "): X or U on the IO bus, never read as 0"
              severity failure;
            -- pragma translate_on
            set_ac(clean(io_data_i));          -- in hardware a plain wire
            goto_fetch;
          when EX_OUT =>                       -- the 3rd clock: data on the bus; the 4th: the strobe
            state_v := EX_OUT2;
          when EX_OUT2 =>                      -- devices latch at the end of this clock
            io_data_o  <= (others => '0');
            goto_fetch;
          when EX_LOADX =>
            set_ac(xreg_v);
            goto_fetch;
          when EX_LOADY =>
            set_ac(yreg_v);
            goto_fetch;
          when EX_STOREX =>
            xreg_v := ac;
            goto_fetch;
          when EX_STOREY =>
            yreg_v := ac;
            goto_fetch;
          when EX_INCX =>
            xreg_v := std_logic_vector(unsigned(xreg_v) + 1);
            goto_fetch;
          when EX_INCY =>
            yreg_v := std_logic_vector(unsigned(yreg_v) + 1);
            goto_fetch;
          when EX_MULT =>                      -- {HI,LO} <- signed(AC) * signed(M[x]); AC unchanged
            hilo_v := mult_product;
            goto_fetch;
          when EX_MLO =>
            set_ac(hilo_v(15 downto 0));
            goto_fetch;
          when EX_MHI =>
            set_ac(hilo_v(31 downto 16));
            goto_fetch;
          when EX_DIV =>
            set_ac(div_quotient);
            remai_v := div_remain;
            goto_fetch;
          when EX_DREM =>
            set_ac(remai_v);
            goto_fetch;
        end case;
      end if;
      -- The flags that follow the state, each '1' exactly in the clocks of its states,
      -- from the next state (state_v now): the values the states that enter and leave
      -- them used to set and clear, but each one comparison instead of a multiplexer
      -- over those states (the Verilator model evaluates it at every clock); assigned
      -- only when they change (GHDL: no transaction in the other clocks), with the
      -- comparison itself (the netlist's "changed ? new : old" is then just "new" to
      -- the C++ compiler).
      on_v := state_v = FETCH;
      if (fetch_o = '1') /= on_v then
        fetch_o <= bit_of(on_v);
      end if;
      -- the RAM address is the RAM output: IR[9:0] in DECODE, the pointer in EX_ILOAD
      on_v := state_v = DECODE or state_v = EX_ILOAD;
      if (addr_from_mdr = '1') /= on_v then
        addr_from_mdr <= bit_of(on_v);
      end if;
      -- STORE's and ISTORE's write at the end of the 3rd / 4th clock
      on_v := state_v = EX_STORE or state_v = EX_ISTORE2;
      if (mw = '1') /= on_v then
        mw <= bit_of(on_v);
      end if;
      -- the strobe: IN's 3rd clock, OUT's 4th
      on_v := state_v = EX_IN or state_v = EX_OUT2;
      if (io_cycle_o = '1') /= on_v then
        io_cycle_o <= bit_of(on_v);
      end if;
      on_v := state_v = EX_OUT2;
      if (io_write_o = '1') /= on_v then
        io_write_o <= bit_of(on_v);
      end if;
      -- the LPM units' operand isolation: MDR only in their instructions' 3rd clock
      on_v := state_v = EX_MULT or state_v = EX_DIV or state_v = EX_SHIFT2 or state_v = EX_SHIFT3;
      if (lpm_sel = '1') /= on_v then
        lpm_sel <= bit_of(on_v);
      end if;
      if WAVE_STATE then
        state_pos <= state_t'pos(state_v);
      end if;
    end if;
  end process cpu;

end architecture rtl;
