-- The DE2's small IO devices: red LEDs (LEDS 0x01), green LEDs (GLED 0x07),
-- slide switches (SWITCHES 0x00) and push buttons KEY3..KEY1 (XIO 0x03).
-- Switch and key inputs pass a two-flip-flop synchroniser (2 clocks of latency).
library ieee;
use ieee.std_logic_1164.all;

entity board_regs is
  port (
    clk_i         : in  std_logic;
    rstn_i        : in  std_logic;                      -- synchronous, active low: LEDs off
    io_write_i    : in  std_logic;                      -- high for OUT
    io_data_i     : in  std_logic_vector(15 downto 0);  -- the bus (OUT data)
    cs_switches_i : in  std_logic;
    cs_leds_i     : in  std_logic;
    cs_xio_i      : in  std_logic;
    cs_gled_i     : in  std_logic;
    sw_i          : in  std_logic_vector(15 downto 0);  -- SW15..SW0, 1 = up (asynchronous)
    key_i         : in  std_logic_vector(3 downto 1);   -- KEY3..KEY1, 0 = pressed (asynchronous)
    ledr_o        : out std_logic_vector(15 downto 0);  -- LEDR15..LEDR0, 1 = lit
    ledg_o        : out std_logic_vector(7 downto 0);   -- LEDG7..LEDG0, 1 = lit
    rdata_o       : out std_logic_vector(15 downto 0);  -- IN data, 0 unless answering
    rvalid_o      : out std_logic                       -- answering an IN this clock
  );
end entity board_regs;

architecture rtl of board_regs is
  signal sw_meta, sw_sync   : std_logic_vector(15 downto 0) := (others => '0');
  signal key_meta, key_sync : std_logic_vector(3 downto 1)  := (others => '1');
  signal ledr               : std_logic_vector(15 downto 0) := (others => '0');
  signal ledg               : std_logic_vector(7 downto 0)  := (others => '0');
  signal rd_switches, rd_xio : std_logic;
begin
  input_sync : process (clk_i)
  begin
    if rising_edge(clk_i) then
      sw_meta  <= sw_i;
      sw_sync  <= sw_meta;
      key_meta <= key_i;
      key_sync <= key_meta;
    end if;
  end process input_sync;

  led_registers : process (clk_i)
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        ledr <= (others => '0');
        ledg <= (others => '0');
      elsif io_write_i = '1' then
        if cs_leds_i = '1' then
          ledr <= to_01(io_data_i);
        end if;
        if cs_gled_i = '1' then
          ledg <= to_01(io_data_i(7 downto 0));
        end if;
      end if;
    end if;
  end process led_registers;

  ledr_o <= ledr;
  ledg_o <= ledg;

  rd_switches <= cs_switches_i and not io_write_i;
  rd_xio      <= cs_xio_i and not io_write_i;
  rvalid_o    <= rd_switches or rd_xio;
  rdata_o     <= to_x01(sw_sync) when rd_switches = '1' else
                 (15 downto 3 => '0') & to_x01(key_sync) when rd_xio = '1' else
                 (others => '0');
end architecture rtl;
