-- io_access_monitor: simulation only (the harness's, in tb/hdl; not in rtl/, not in the
-- synthesized design). Watches SCOMP's IO accesses and counts the INs and OUTs to an IO
-- address where no device answers on the run's board, for the co-simulation engines
-- (tb/cosim/io_monitor.py, the same record the ISS engine keeps).
--
-- SCOMP's IO accesses: the clocked form (the Verilator engine's) reads SCOMP's own strobe
-- (rtl/scomp.vhd's io_cycle_o/io_write_o, which de2_top shows as observation ports); the
-- event form (GHDL's board_sim, woken by fetch_i and rstn_i only) knows them from de2_top's
-- other observation ports: an IN (3 clocks) and an OUT (4 clocks) strobe in their last
-- clock, so an access ends at the edge where the next FETCH begins (fetch_o rises), IR
-- still holding it, and it counts if no edge since its own FETCH began saw rstn_i low
-- (SCOMP goes to RESET at such an edge). tests/hdl/test_io_monitor.py checks both forms
-- against SCOMP's own strobe through resets at any clock of an instruction.
--
-- Which addresses have a device: mapped_i, written once by the harness from
-- scomp/board_map.py (UnmappedIo.mapped_hex(): bit a = a device answers at address a on
-- the run's board profile), so the table has one home.
--
-- What the harness reads once per plant step (the link's OUTPUT_FIELDS, tb/cosim/link.py):
-- count_o, the accesses with no device since power-on (wraps at 2^32), and the first such
-- access of the current plant step: its rising edge (edges since power-on, edge 0 the
-- first; mod 2^32), the PC of the IN/OUT, its address and whether it was an OUT. The
-- harness toggles step_i at each step boundary (as it applies the next step's inputs):
-- the first edge that sees the toggle starts a new step. The first_* ports change only
-- when a new step's first access is latched; count_o only when one is counted.
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

use work.scomp_pkg.all;

entity io_access_monitor is
  generic (
    -- false: the clocked form (GHDL converts it for the Verilator engine: written for the
    -- netlist Verilator evaluates at every board clock, so as little as can be). true: the
    -- event form for GHDL (board_sim), woken by fetch_i and rstn_i only, the edge from the
    -- simulated time (rising edge k at CLK_HZ's half period + k periods, as board_sim's
    -- clock). The same outputs (tests/hdl/test_io_monitor.py runs both on one bus)
    EVENTS : boolean  := false;
    CLK_HZ : positive := 100_000     -- the event form only
  );
  port (
    clk_i        : in  std_logic;
    rstn_i       : in  std_logic;                        -- the reset SCOMP sees (de2_top's rstn_o)
    fetch_i      : in  std_logic;                        -- de2_top's fetch_o
    ir_i         : in  std_logic_vector(15 downto 0);    -- de2_top's ir_o
    pc_i         : in  std_logic_vector(9 downto 0);     -- de2_top's pc_o
    io_cycle_i   : in  std_logic := '0';                 -- de2_top's io_cycle_o/io_write_o: SCOMP's
    io_write_i   : in  std_logic := '0';                 -- strobe (the clocked form reads only these)
    mapped_i     : in  std_logic_vector(255 downto 0);   -- bit a: a device at IO address a
    step_i       : in  std_logic;                        -- toggled at each plant step boundary
    count_o      : out std_logic_vector(31 downto 0) := (others => '0');
    first_edge_o : out std_logic_vector(31 downto 0) := (others => '0');
    first_pc_o   : out std_logic_vector(9 downto 0)  := (others => '0');
    first_addr_o : out std_logic_vector(7 downto 0)  := (others => '0');
    first_out_o  : out std_logic := '0'
  );
end entity io_access_monitor;

architecture sim of io_access_monitor is
  constant PERIOD_c : time := 1 sec / CLK_HZ;        -- board_sim's clock: rising edge k at
  constant FIRST_c  : time := PERIOD_c - PERIOD_c / 2;  -- FIRST_c + k x PERIOD_c
begin
  -- The clocked form: the strobe clock ending at this edge, looked up. Verilator evaluates
  -- a net at every board clock unless it is used once (docs/verilator.md): the counters are
  -- 32-bit unsigned (one add each, wrapping at 2^32 by themselves), count_o is the counter
  -- itself, and the table lookup a word of mapped_i chosen by a tree of 2-way choices on
  -- IR's address bits 7..5 (each used once: only the taken side runs), then a bit of it by
  -- a 32-bit shift (an index into all 256 bits became a 256-way multiplexer tree or a
  -- 256-bit shift there). A form deciding only at each FETCH, on clocks derived from
  -- fetch_i, cost more (Verilator's extra scheduling rounds).
  clocked_form : if not EVENTS generate
  signal count_r : unsigned(31 downto 0) := (others => '0');
  begin
  watch : process (clk_i)
    variable edge_v   : unsigned(31 downto 0) := (others => '0');   -- this edge's number
    variable step_v   : std_logic := '0';          -- step_i at the edge before
    variable first_v  : boolean := false;          -- this step's first access is latched
    variable word_v   : std_logic_vector(31 downto 0);   -- the word of mapped_i with IR's address
    variable device_v : unsigned(31 downto 0);     -- that word from IR's address down
    variable hit_v    : boolean;                   -- this edge counts an access
  begin
    if rising_edge(clk_i) then
      if step_i /= step_v then                      -- a new plant step from this edge on
        first_v := false;
      end if;
      step_v := step_i;
      -- the strobe clock ending here, unless this edge resets SCOMP (the devices with it), to an
      -- address with no device. Without a strobe the word is all ones (as if a device answered):
      -- a netlist then chooses among the eight words only at a strobe clock (a 32-bit mux on
      -- the strobe; a 1-bit decision there became an AND, both sides built at every clock)
      word_v := (others => '1');
      if io_cycle_i = '1' and rstn_i = '1' then
        if ir_i(7) = '0' then
          if ir_i(6) = '0' then
            if ir_i(5) = '0' then word_v := mapped_i(31 downto 0);
            else                  word_v := mapped_i(63 downto 32); end if;
          else
            if ir_i(5) = '0' then word_v := mapped_i(95 downto 64);
            else                  word_v := mapped_i(127 downto 96); end if;
          end if;
        else
          if ir_i(6) = '0' then
            if ir_i(5) = '0' then word_v := mapped_i(159 downto 128);
            else                  word_v := mapped_i(191 downto 160); end if;
          else
            if ir_i(5) = '0' then word_v := mapped_i(223 downto 192);
            else                  word_v := mapped_i(255 downto 224); end if;
          end if;
        end if;
      end if;
      device_v := shift_right(unsigned(word_v), to_integer(unsigned(ir_i(4 downto 0))));
      hit_v    := device_v(0) /= '1';
      if hit_v then
        count_r <= count_r + 1;
        if not first_v then
          first_v := true;
          first_edge_o <= std_logic_vector(edge_v);
          first_pc_o   <= std_logic_vector(unsigned(pc_i) - 1);   -- FETCH counted PC past it
          first_addr_o <= ir_i(7 downto 0);
          first_out_o  <= io_write_i;
        end if;
      end if;
      edge_v := edge_v + 1;                         -- the next edge's number
    end if;
  end process watch;
  count_o <= std_logic_vector(count_r);
  end generate clocked_form;

  -- The event form (GHDL): a FETCH begins (fetch_i rises) at the edge that ends the last
  -- clock of the instruction before it, which for an IN or an OUT is its strobe clock; it
  -- ran whole if no reset came since its own FETCH began (a reset leaves IR as it was).
  -- The fetch is taken before a reset seen at the same time: that reset comes from the
  -- synchroniser at this edge, and SCOMP sees it only at the next one.
  event_form : if EVENTS generate
  watch : process (fetch_i, rstn_i)
    variable fetch_v : std_logic := '0';
    variable whole_v : boolean := false;           -- no reset since the current FETCH began
    variable count_lo_v, count_hi_v : natural range 0 to 65535 := 0;
    variable step_v  : std_logic := '0';
    variable first_v : boolean := false;
    variable op_v    : opcode_t;
    variable t_v     : time;
    variable hi_v    : natural;
  begin
    if fetch_i /= fetch_v then
      fetch_v := fetch_i;
      if fetch_i = '1' then
        op_v := to_integer(unsigned(ir_i(15 downto 10)));
        if whole_v and (op_v = OP_IN_c or op_v = OP_OUT_c)
           and mapped_i(to_integer(unsigned(ir_i(7 downto 0)))) /= '1' then
          if step_i /= step_v then                 -- the first access of a new plant step
            step_v  := step_i;
            first_v := false;
          end if;
          if count_lo_v = 65535 then
            count_lo_v := 0;
            count_hi_v := (count_hi_v + 1) mod 65536;
          else
            count_lo_v := count_lo_v + 1;
          end if;
          count_o <= std_logic_vector(to_unsigned(count_hi_v, 16)) & std_logic_vector(to_unsigned(count_lo_v, 16));
          if not first_v then
            first_v := true;
            t_v  := now - FIRST_c;                 -- this edge: k x PERIOD_c after edge 0
            hi_v := t_v / (PERIOD_c * 65536);
            first_edge_o <= std_logic_vector(to_unsigned(hi_v mod 65536, 16))
                            & std_logic_vector(to_unsigned((t_v - hi_v * (PERIOD_c * 65536)) / PERIOD_c, 16));
            first_pc_o   <= std_logic_vector(unsigned(pc_i) - 1);   -- FETCH counted PC past it
            first_addr_o <= ir_i(7 downto 0);
            if op_v = OP_OUT_c then
              first_out_o <= '1';
            else
              first_out_o <= '0';
            end if;
          end if;
        end if;
        whole_v := true;                           -- the instruction that begins now
      end if;
    end if;
    if rstn_i /= '1' then
      whole_v := false;
    end if;
  end process watch;
  end generate event_form;
end architecture sim;
