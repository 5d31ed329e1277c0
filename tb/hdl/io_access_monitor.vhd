-- io_access_monitor: simulation only (the harness's, in tb/hdl; not in rtl/, not in the
-- synthesized design). Watches SCOMP's IO accesses and counts the INs and OUTs to an IO
-- address where no device answers on the run's board, for the co-simulation engines
-- (tb/cosim/io_monitor.py, the same record the ISS engine keeps).
--
-- The IO strobe (rtl/scomp.vhd's io_cycle_o/io_write_o, internal to de2_top) is known
-- from de2_top's observation ports: an IN (3 clocks) and an OUT (4 clocks) strobe in
-- their last clock, so an access ends at the edge where the next FETCH begins (fetch_o
-- rises), IR still holding it; the access counts if no edge since its own FETCH began
-- saw rstn_i low (SCOMP goes to RESET at such an edge). tests/hdl/test_io_monitor.py
-- checks the count against SCOMP's own strobe through resets at any clock of an
-- instruction, and the two forms below against each other.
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
    -- false: the fetch form (GHDL converts it for the Verilator engine: no decision at a
    -- clock without a FETCH). true: the event form for GHDL (board_sim), woken by fetch_i and
    -- rstn_i only, the edge from the simulated time (rising edge k at CLK_HZ's half period
    -- + k periods, as board_sim's clock). The same outputs (tests/hdl/test_io_monitor.py
    -- runs both on one bus)
    EVENTS : boolean  := false;
    CLK_HZ : positive := 100_000     -- the event form only
  );
  port (
    clk_i        : in  std_logic;
    rstn_i       : in  std_logic;                        -- the reset SCOMP sees (de2_top's rstn_o)
    fetch_i      : in  std_logic;                        -- de2_top's fetch_o
    ir_i         : in  std_logic_vector(15 downto 0);    -- de2_top's ir_o
    pc_i         : in  std_logic_vector(9 downto 0);     -- de2_top's pc_o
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
  -- The fetch form (the Verilator engine's, converted by GHDL): the event form's rule on
  -- clocks of its own. A FETCH begins (fetch_i rises) at the edge that ends the last clock
  -- of the instruction before it, which for an IN or an OUT is its strobe clock. Verilator
  -- evaluates a converted net at every edge of the clocks whose registers it reads: so at
  -- every board clock only the edge count and the reset count below run; at each rise of
  -- fetch_i (once an instruction) `ends` copies what the decision needs, and `decide`
  -- decides on those copies at the rise of `armed` (high from that rise of fetch_i to its
  -- fall). Read at every board clock instead, the same decision cost 15 % of the board's
  -- work per clock at 12.5 MHz (callgrind, docs/verilator.md).
  fetch_form : if not EVENTS generate
    signal edges_r     : unsigned(31 downto 0) := (others => '0');  -- rising edges of clk_i so far
    signal resets_r    : unsigned(31 downto 0) := (others => '0');  -- resets SCOMP has seen (edges that saw rstn_i fall)
    signal rstn_seen_r : std_logic := '1';        -- rstn_i at the last edge (power-on counts as a reset)
    -- at the last rise of fetch_i: IR (the instruction that ended), PC (one past it), the edge
    -- count (the rise's edge + 1), the step's toggle, the reset count; the count at the rise before
    signal ir_c        : std_logic_vector(15 downto 0) := (others => '0');
    signal pc_c        : std_logic_vector(9 downto 0)  := (others => '0');
    signal edges_c     : unsigned(31 downto 0) := (others => '0');
    signal step_c      : std_logic := '0';
    signal resets_c, resets_before_c : unsigned(31 downto 0) := (others => '0');
    signal fetched_c, fetched_before_c : boolean := false;    -- a FETCH began since power-on (before the last)
    signal armed_set, armed_clr : std_logic := '0';
    signal armed       : std_logic;
  begin
    count_clocks : process (clk_i)
    begin
      if rising_edge(clk_i) then
        edges_r <= edges_r + 1;
        if rstn_i /= '1' and rstn_seen_r = '1' then   -- SCOMP resets at this edge
          resets_r <= resets_r + 1;
        end if;
        rstn_seen_r <= rstn_i;
      end if;
    end process count_clocks;

    -- a reset whose fall SCOMP sees at the edge where fetch_i rises counts after it (the
    -- instruction ended first: as the event form's); resets_r moves one edge after rstn_i
    ends : process (fetch_i)
    begin
      if rising_edge(fetch_i) then
        ir_c             <= ir_i;
        pc_c             <= pc_i;
        edges_c          <= edges_r;
        step_c           <= step_i;
        resets_c         <= resets_r;
        resets_before_c  <= resets_c;
        fetched_c        <= true;
        fetched_before_c <= fetched_c;
        armed_set        <= not armed_clr;
      end if;
    end process ends;

    disarm : process (fetch_i)
    begin
      if falling_edge(fetch_i) then
        armed_clr <= armed_set;
      end if;
    end process disarm;
    armed <= armed_set xor armed_clr;

    decide : process (armed)
      variable count_v  : unsigned(31 downto 0) := (others => '0');
      variable step_v   : std_logic := '0';
      variable first_v  : boolean := false;          -- this step's first access is latched
      variable op_v     : opcode_t;
      variable device_v : unsigned(255 downto 0);    -- mapped_i from IR's address down
    begin
      if rising_edge(armed) then
        op_v := to_integer(unsigned(ir_c(15 downto 10)));
        -- the instruction ran whole: it had a FETCH of its own and no reset since then
        if fetched_before_c and resets_c = resets_before_c and (op_v = OP_IN_c or op_v = OP_OUT_c) then
          device_v := shift_right(unsigned(mapped_i), to_integer(unsigned(ir_c(7 downto 0))));
          if device_v(0) /= '1' then
            if step_c /= step_v then                 -- the first access of a new plant step
              step_v  := step_c;
              first_v := false;
            end if;
            count_v := count_v + 1;
            count_o <= std_logic_vector(count_v);
            if not first_v then
              first_v := true;
              first_edge_o <= std_logic_vector(edges_c - 1);
              first_pc_o   <= std_logic_vector(unsigned(pc_c) - 1);   -- FETCH counted PC past it
              first_addr_o <= ir_c(7 downto 0);
              if op_v = OP_OUT_c then
                first_out_o <= '1';
              else
                first_out_o <= '0';
              end if;
            end if;
          end if;
        end if;
      end if;
    end process decide;
  end generate fetch_form;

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
