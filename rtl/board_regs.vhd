-- The DE2's small IO devices: push buttons (KEY0 = the board reset; KEY3..KEY1 on XIO 0x03),
-- slide switches (SWITCHES 0x00), red LEDs (LEDS 0x01) and green LEDs (GLED 0x07).
-- Keys and switches pass a two-flip-flop synchroniser (2 clocks of latency); the
-- synchronised KEY0 starts low, so it is also the power-on reset.
library ieee;
use ieee.std_logic_1164.all;

entity board_regs is
  port (
    clk_i         : in  std_logic;
    rstn_o        : out std_logic;                      -- KEY0 synchronised: the reset of SCOMP and every device
    io_write_i    : in  std_logic;                      -- high for OUT
    io_data_i     : in  std_logic_vector(15 downto 0);  -- the bus (OUT data)
    cs_switches_i : in  std_logic;
    cs_leds_i     : in  std_logic;
    cs_xio_i      : in  std_logic;
    cs_gled_i     : in  std_logic;
    sw_i          : in  std_logic_vector(15 downto 0);  -- SW15..SW0, 1 = up (asynchronous)
    key_i         : in  std_logic_vector(3 downto 0);   -- KEY3..KEY0, 0 = pressed (asynchronous)
    ledr_o        : out std_logic_vector(15 downto 0);  -- LEDR15..LEDR0, 1 = lit
    ledg_o        : out std_logic_vector(7 downto 0);   -- LEDG7..LEDG0, 1 = lit
    rdata_o       : out std_logic_vector(15 downto 0);  -- IN data, 0 unless answering
    rvalid_o      : out std_logic                       -- answering an IN this clock
  );
end entity board_regs;

architecture rtl of board_regs is
  signal sw_meta, sw_sync   : std_logic_vector(15 downto 0) := (others => '0');
  signal key_meta, key_sync : std_logic_vector(3 downto 0)  := (others => '0');  -- KEY0 "pressed" at power-on
  signal ledr               : std_logic_vector(15 downto 0) := (others => '0');
  signal ledg               : std_logic_vector(7 downto 0)  := (others => '0');
  signal rd_switches, rd_xio : std_logic;
begin
  -- one process for the synchronisers and the LED registers (each clocked process costs
  -- simulation time on every clock)
  sync_and_leds : process (clk_i)
  begin
    if rising_edge(clk_i) then
      -- assigned only while an input changes (a vector assignment every clock costs time)
      if sw_i /= sw_meta or sw_meta /= sw_sync then
        sw_meta <= to_x01(sw_i);
        sw_sync <= sw_meta;
      end if;
      if key_i /= key_meta or key_meta /= key_sync then
        key_meta <= to_x01(key_i);
        key_sync <= key_meta;
      end if;
      if key_sync(0) /= '1' then               -- in reset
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
  end process sync_and_leds;

  rstn_o <= key_sync(0);
  ledr_o <= ledr;
  ledg_o <= ledg;

  rd_switches <= cs_switches_i and not io_write_i;
  rd_xio      <= cs_xio_i and not io_write_i;
  rvalid_o    <= rd_switches or rd_xio;
  rdata_o     <= sw_sync when rd_switches = '1' else
                 (15 downto 3 => '0') & key_sync(3 downto 1) when rd_xio = '1' else
                 (others => '0');
end architecture rtl;
