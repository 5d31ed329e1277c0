-- The DE2's small IO devices: push buttons (KEY0 = the board reset; KEY3..KEY1 on XIO 0x03),
-- slide switches (SWITCHES 0x00), red LEDs (LEDS 0x01) and green LEDs (GLED 0x07).
-- Keys and switches pass a two-flip-flop synchroniser (2 clocks of latency); the
-- synchronised KEY0 starts low, so it is also the power-on reset.
-- SIM_EVENT_DRIVEN (simulation only, not synthesizable): the process sleeps while the
-- inputs are settled, no LED register is written and the reset is off, instead of waking
-- at every clock edge; the same registers at every clock edge
-- (tests/test_board_event_driven.py).
library ieee;
use ieee.std_logic_1164.all;

entity board_regs is
  generic (
    SIM_EVENT_DRIVEN : boolean := false   -- simulation only: sleep while idle (see above)
  );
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

  -- the registers' work at a rising clock edge (both processes below do it)
  procedure clock_edge(signal sw_meta_s, sw_sync_s   : out std_logic_vector(15 downto 0);
                       signal key_meta_s, key_sync_s : out std_logic_vector(3 downto 0);
                       signal ledr_s                 : out std_logic_vector(15 downto 0);
                       signal ledg_s                 : out std_logic_vector(7 downto 0)) is
  begin
    -- assigned only while an input changes (a vector assignment every clock costs time)
    if sw_i /= sw_meta or sw_meta /= sw_sync then
      sw_meta_s <= to_x01(sw_i);
      sw_sync_s <= sw_meta;
    end if;
    if key_i /= key_meta or key_meta /= key_sync then
      key_meta_s <= to_x01(key_i);
      key_sync_s <= key_meta;
    end if;
    if key_sync(0) /= '1' then               -- in reset
      ledr_s <= (others => '0');
      ledg_s <= (others => '0');
    elsif io_write_i = '1' then
      if cs_leds_i = '1' then
        ledr_s <= to_01(io_data_i);
      end if;
      if cs_gled_i = '1' then
        ledg_s <= to_01(io_data_i(7 downto 0));
      end if;
    end if;
  end procedure clock_edge;
begin
  -- one process for the synchronisers and the LED registers (each clocked process costs
  -- simulation time on every clock)
  clocked : if not SIM_EVENT_DRIVEN generate
    sync_and_leds : process (clk_i)
    begin
      if rising_edge(clk_i) then
        clock_edge(sw_meta, sw_sync, key_meta, key_sync, ledr, ledg);
      end if;
    end process sync_and_leds;
  end generate clocked;

  -- The same registers, awake only at the clock edges where they may change: while an
  -- input is passing the synchroniser, in reset, or while an LED register is written, the
  -- process waits for the next rising edge; otherwise it sleeps until one of these
  -- holds, then waits for the next rising edge (or takes this one when the change came
  -- in the very delta of the edge, as a clocked process would see it).
  event_driven : if SIM_EVENT_DRIVEN generate
    sync_and_leds : process
      impure function active return boolean is
      begin
        return sw_i /= sw_meta or sw_meta /= sw_sync or key_i /= key_meta or key_meta /= key_sync
               or key_sync(0) /= '1' or (io_write_i = '1' and (cs_leds_i = '1' or cs_gled_i = '1'));
      end function active;
    begin
      if active then
        wait until rising_edge(clk_i);
      else
        wait on sw_i, sw_meta, sw_sync, key_i, key_meta, key_sync, io_write_i, cs_leds_i, cs_gled_i
          until active;
        if not rising_edge(clk_i) then
          wait until rising_edge(clk_i);
        end if;
      end if;
      clock_edge(sw_meta, sw_sync, key_meta, key_sync, ledr, ledg);
    end process sync_and_leds;
  end generate event_driven;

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
