-- io_monitor_bench: SCOMP (rtl/scomp.vhd) with both forms of tb/hdl/io_access_monitor.vhd on
-- its bus, on board_sim's clock (rising edge k at half a period + k periods). Clock for clock
-- it checks that the count SCOMP's own strobe gives (at an address mapped_i says has no
-- device, on an edge that does not reset SCOMP) is the clocked form's (the Verilator
-- engine's), and that the event form's outputs (GHDL's board_sim, which knows the accesses
-- from FETCH, IR and the reset only) are the clocked form's. reset_i is taken at the next
-- rising edge (as the board's synchroniser gives SCOMP its reset). tb/benches/io_monitor_check.py drives it (tests/hdl/test_io_monitor.py).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity io_monitor_bench is
  generic (
    MEM_INIT_FILE : string   := "";
    CLK_HZ        : positive := 100_000
  );
  port (
    reset_i      : in  std_logic := '1';
    mapped_i     : in  std_logic_vector(255 downto 0) := (others => '1');
    step_i       : in  std_logic := '0';
    count_o      : out std_logic_vector(31 downto 0);   -- the clocked form's
    count_ev_o   : out std_logic_vector(31 downto 0);   -- the event form's
    first_edge_o : out std_logic_vector(31 downto 0);   -- the clocked form's step first
    first_pc_o   : out std_logic_vector(9 downto 0);
    first_addr_o : out std_logic_vector(7 downto 0);
    first_out_o  : out std_logic;
    strobes_o    : out std_logic_vector(31 downto 0);   -- SCOMP's own IO strobes so far
    expected_o   : out std_logic_vector(31 downto 0);   -- ... of them, those with no device
    mismatches_o : out std_logic_vector(31 downto 0)    -- clocks where a check failed
  );
end entity io_monitor_bench;

architecture sim of io_monitor_bench is
  constant PERIOD_c : time := 1 sec / CLK_HZ;
  constant HIGH_c   : time := PERIOD_c / 2;
  constant LOW_c    : time := PERIOD_c - HIGH_c;
  constant IO_IDLE_c : std_logic_vector(15 downto 0) := (others => '0');
  signal clk, rstn : std_logic := '0';
  signal io_addr   : std_logic_vector(7 downto 0);
  signal io_data   : std_logic_vector(15 downto 0);
  signal io_cycle, io_write, fetch, halt : std_logic;
  signal pc        : std_logic_vector(9 downto 0);
  signal ac, ir, dbg_data : std_logic_vector(15 downto 0);
  signal count_c, count_e, edge_c, edge_e : std_logic_vector(31 downto 0);
  signal pc_c, pc_e     : std_logic_vector(9 downto 0);
  signal addr_c, addr_e : std_logic_vector(7 downto 0);
  signal out_c, out_e   : std_logic;
begin
  clock : process
  begin
    wait for LOW_c;
    clk <= '1';
    wait for HIGH_c;
    clk <= '0';
  end process clock;

  reset_sync : process (clk)
  begin
    if rising_edge(clk) then
      rstn <= not reset_i;
    end if;
  end process reset_sync;

  cpu : entity work.scomp
    generic map (MEM_INIT_FILE => MEM_INIT_FILE)
    port map (
      clk_i => clk, rstn_i => rstn,
      io_addr_o => io_addr, io_data_o => io_data, io_data_i => IO_IDLE_c,
      io_cycle_o => io_cycle, io_write_o => io_write,
      pc_o => pc, ac_o => ac, ir_o => ir, fetch_o => fetch, halt_o => halt,
      dbg_clk_i => '0', dbg_addr_i => (others => '0'), dbg_data_o => dbg_data
    );

  clocked : entity work.io_access_monitor
    generic map (EVENTS => false)
    port map (clk_i => clk, rstn_i => rstn, fetch_i => fetch, ir_i => ir, pc_i => pc, io_cycle_i => io_cycle,
              io_write_i => io_write, mapped_i => mapped_i, step_i => step_i, count_o => count_c,
              first_edge_o => edge_c, first_pc_o => pc_c, first_addr_o => addr_c, first_out_o => out_c);

  events : entity work.io_access_monitor
    generic map (EVENTS => true, CLK_HZ => CLK_HZ)
    port map (clk_i => clk, rstn_i => rstn, fetch_i => fetch, ir_i => ir, pc_i => pc, mapped_i => mapped_i,
              step_i => step_i, count_o => count_e,
              first_edge_o => edge_e, first_pc_o => pc_e, first_addr_o => addr_e, first_out_o => out_e);

  count_o <= count_c;
  count_ev_o <= count_e;
  first_edge_o <= edge_c;
  first_pc_o <= pc_c;
  first_addr_o <= addr_c;
  first_out_o <= out_c;

  check : process (clk)
    variable strobes_v, expected_v, bad_v : natural := 0;
    procedure fail(what : string) is
    begin
      bad_v := bad_v + 1;
      if bad_v <= 10 then
        report "io_monitor_bench: " & what severity error;
      end if;
    end procedure fail;
  begin
    if rising_edge(clk) then                       -- the clock that ends here
      if io_cycle = '1' then
        strobes_v := strobes_v + 1;
        if rstn = '1' and mapped_i(to_integer(unsigned(io_addr))) /= '1' then
          expected_v := expected_v + 1;
        end if;
      end if;
    elsif falling_edge(clk) then                   -- every output settled after that edge
      if to_integer(unsigned(count_c)) /= expected_v then
        fail("count " & integer'image(to_integer(unsigned(count_c))) & ", SCOMP's strobes give "
             & integer'image(expected_v));
      end if;
      if count_e /= count_c or edge_e /= edge_c or pc_e /= pc_c or addr_e /= addr_c or out_e /= out_c then
        fail("the event form's outputs differ from the clocked form's");
      end if;
      strobes_o    <= std_logic_vector(to_unsigned(strobes_v, 32));
      expected_o   <= std_logic_vector(to_unsigned(expected_v, 32));
      mismatches_o <= std_logic_vector(to_unsigned(bad_v, 32));
    end if;
  end process check;
end architecture sim;
