-- The DE2's small IO devices: KEY0 (the board reset), SWITCHES 0x00, LEDS 0x01, XIO 0x03
-- (KEY3..KEY1, the robot's DI10..DI0), GLED 0x08; LEDR16/17 the robot's power-fail/alive.
library ieee;
use ieee.std_logic_1164.all;

entity board_regs is
  port (
    clk_i         : in  std_logic;
    rstn_o        : out std_logic;                      -- KEY0 synchronised: the reset of SCOMP and every device
    io_write_i    : in  std_logic;                      -- high for OUT
    io_data_i     : in  std_logic_vector(15 downto 0);  -- SCOMP's OUT data
    cs_switches_i : in  std_logic;
    cs_leds_i     : in  std_logic;
    cs_xio_i      : in  std_logic;
    cs_gled_i     : in  std_logic;
    sw_i          : in  std_logic_vector(15 downto 0);  -- SW15..SW0, 1 = up (asynchronous)
    key_i         : in  std_logic_vector(3 downto 0);   -- KEY3..KEY0, 0 = pressed (asynchronous)
    di_i          : in  std_logic_vector(10 downto 0);  -- the robot's digital inputs DI10..DI0 (asynchronous)
    ledr_o        : out std_logic_vector(17 downto 0);  -- LEDR17..LEDR0, 1 = lit
    ledg_o        : out std_logic_vector(8 downto 0);   -- LEDG8..LEDG0, 1 = lit
    rdata_o       : out std_logic_vector(15 downto 0)   -- IN data, x"0000" unless answering an IN
  );
end entity board_regs;

architecture rtl of board_regs is
  -- two-flip-flop synchronisers, the three inputs side by side in one pair of registers
  -- (for the Verilator engine two registers to copy at every clock instead of six);
  -- KEY0's start "pressed", so it is also the power-on reset
  signal meta, sync : std_logic_vector(30 downto 0) := (others => '0');  -- SW15..0 & DI10..0 & KEY3..0
  alias sw_sync  : std_logic_vector(15 downto 0) is sync(30 downto 15);
  alias key_meta : std_logic_vector(3 downto 0)  is meta(3 downto 0);
  alias key_sync : std_logic_vector(3 downto 0)  is sync(3 downto 0);
  signal leds               : std_logic_vector(15 downto 0) := (others => '0');
  signal gled               : std_logic_vector(15 downto 0) := (others => '0');
begin
  sync_and_latches : process (clk_i)
  begin
    if rising_edge(clk_i) then
      meta <= sw_i & di_i & key_i;
      sync <= meta;
      if key_sync(0) = '0' then              -- in reset
        leds <= (others => '0');
        gled <= (others => '0');
      elsif io_write_i = '1' then
        if cs_leds_i = '1' then
          leds <= io_data_i;
        end if;
        if cs_gled_i = '1' then
          gled <= io_data_i;
        end if;
      end if;
    end if;
  end process sync_and_latches;

  rstn_o <= key_sync(0);
  ledr_o <= '1' & '0' & leds;                -- LEDR17 alive, LEDR16 power-fail (both the robot's lines)
  ledg_o <= gled(8 downto 0);

  -- XIO: "00", DI10..DI0, KEY3..KEY1 (sync(14 downto 1))
  rdata_o <= sw_sync                   when cs_switches_i = '1' and io_write_i = '0' else
             "00" & sync(14 downto 1)  when cs_xio_i = '1' and io_write_i = '0' else
             (others => '0');
end architecture rtl;
