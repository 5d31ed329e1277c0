-- Test bench top for the LCD controller alone: slcd driving the behavioural HD44780,
-- a clock generated in VHDL, and a one-clock write port standing in for the IO bus.
library ieee;
use ieee.std_logic_1164.all;

entity lcd_bench is
  generic (
    CLK_HZ       : positive := 100_000;
    LCD_FAST_SIM : boolean  := false
  );
  port (
    clk_o        : out std_logic;                       -- the bench clock (Python syncs writes to it)
    rstn_i       : in  std_logic := '1';                -- synchronous, active low
    wr_i         : in  std_logic := '0';                -- one clock: an OUT ...
    ascii_i      : in  std_logic := '0';                -- ... to LCDA (1) or LCD (0)
    data_i       : in  std_logic_vector(15 downto 0) := (others => '0');
    lcd_on_o     : out std_logic;
    lcd_rs_o     : out std_logic;
    lcd_rw_o     : out std_logic;
    lcd_en_o     : out std_logic;
    lcd_data_o   : out std_logic_vector(7 downto 0);
    frame_o      : out std_logic;
    line1_o      : out std_logic_vector(127 downto 0);  -- the VHDL model's rows
    line2_o      : out std_logic_vector(127 downto 0);
    writes_o     : out std_logic_vector(31 downto 0);
    violations_o : out std_logic_vector(15 downto 0)
  );
end entity lcd_bench;

architecture sim of lcd_bench is
  constant PERIOD_c : time := 1 sec / CLK_HZ;
  signal clk : std_logic := '0';
begin
  -- a process, not `clk <= not clk after ..`: with GHDL 2.0 and cocotb, a ReadOnly
  -- callback at time 0 re-ran that concurrent statement and split the clock in two
  clock_gen : process
  begin
    wait for PERIOD_c - PERIOD_c / 2;
    clk <= '1';
    wait for PERIOD_c / 2;
    clk <= '0';
  end process clock_gen;
  clk_o <= clk;

  controller : entity work.slcd
    generic map (CLK_HZ => CLK_HZ, LCD_FAST_SIM => LCD_FAST_SIM)
    port map (
      clk_i => clk, rstn_i => rstn_i, io_write_i => wr_i, io_data_i => data_i,
      cs_lcd_i => wr_i and not ascii_i, cs_lcda_i => wr_i and ascii_i,
      lcd_on_o => lcd_on_o, lcd_rs_o => lcd_rs_o, lcd_rw_o => lcd_rw_o, lcd_en_o => lcd_en_o,
      lcd_data_o => lcd_data_o, frame_o => frame_o
    );

  lcd_module : entity work.hd44780_model
    generic map (CHECK_TIMING => not LCD_FAST_SIM)
    port map (
      lcd_on_i => lcd_on_o, lcd_rs_i => lcd_rs_o, lcd_rw_i => lcd_rw_o, lcd_en_i => lcd_en_o,
      lcd_data_i => lcd_data_o, line1_o => line1_o, line2_o => line2_o,
      writes_o => writes_o, violations_o => violations_o
    );
end architecture sim;
