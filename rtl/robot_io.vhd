-- The AmigoBot's IO registers: wheel encoders (LPOS/RPOS with the LOW-then-HIGH
-- latch), measured velocities, clamped velocity commands, sonar distances and SONAREN.
-- The robot side is plain ports the test bench (the plant) writes and reads at its own rate.
-- SIM_EVENT_DRIVEN (simulation only, not synthesizable): the registers' process sleeps
-- until a chip select or the reset is active instead of waking at every clock edge; the
-- same registers at every clock edge (tests/test_board_event_driven.py).
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity robot_io is
  generic (
    SIM_EVENT_DRIVEN : boolean := false   -- simulation only: sleep while idle (see above)
  );
  port (
    clk_i         : in  std_logic;
    rstn_i        : in  std_logic;                      -- synchronous, active low
    io_write_i    : in  std_logic;                      -- high for OUT
    io_data_i     : in  std_logic_vector(15 downto 0);  -- the bus (OUT data)
    cs_lposlow_i  : in  std_logic;
    cs_lposhigh_i : in  std_logic;
    cs_lvel_i     : in  std_logic;
    cs_lvelcmd_i  : in  std_logic;
    cs_rposlow_i  : in  std_logic;
    cs_rposhigh_i : in  std_logic;
    cs_rvel_i     : in  std_logic;
    cs_rvelcmd_i  : in  std_logic;
    cs_dist_i     : in  std_logic_vector(7 downto 0);   -- bit i: DISTi
    cs_sonaren_i  : in  std_logic;
    rdata_o       : out std_logic_vector(15 downto 0);  -- IN data, 0 unless answering
    rvalid_o      : out std_logic;                      -- answering an IN this clock
    -- robot side
    dist0_i       : in  std_logic_vector(15 downto 0);  -- mm, 0xFFFF = no echo
    dist1_i       : in  std_logic_vector(15 downto 0);
    dist2_i       : in  std_logic_vector(15 downto 0);
    dist3_i       : in  std_logic_vector(15 downto 0);
    dist4_i       : in  std_logic_vector(15 downto 0);
    dist5_i       : in  std_logic_vector(15 downto 0);
    dist6_i       : in  std_logic_vector(15 downto 0);
    dist7_i       : in  std_logic_vector(15 downto 0);
    lpos_i        : in  std_logic_vector(31 downto 0);  -- left encoder count
    rpos_i        : in  std_logic_vector(31 downto 0);  -- right encoder count
    lvel_i        : in  std_logic_vector(15 downto 0);  -- left measured velocity, signed
    rvel_i        : in  std_logic_vector(15 downto 0);  -- right measured velocity, signed
    lvelcmd_o     : out std_logic_vector(15 downto 0);  -- left command, signed, -127..127
    rvelcmd_o     : out std_logic_vector(15 downto 0);  -- right command, signed, -127..127
    sonaren_o     : out std_logic_vector(7 downto 0)    -- bit i enables sonar i
  );
end entity robot_io;

architecture rtl of robot_io is
  constant NO_ECHO_c : std_logic_vector(15 downto 0) := x"FFFF";

  signal lvelcmd, rvelcmd   : std_logic_vector(15 downto 0) := (others => '0');
  signal sonaren            : std_logic_vector(7 downto 0)  := (others => '0');
  signal lpos_high_latched  : std_logic_vector(15 downto 0) := (others => '0');
  signal rpos_high_latched  : std_logic_vector(15 downto 0) := (others => '0');
  signal lpos_latch_valid   : boolean := false;   -- an LPOSLOW read came since the last LPOSHIGH read
  signal rpos_latch_valid   : boolean := false;
  signal reading            : std_logic;
  signal dist_sel           : std_logic_vector(15 downto 0);

  -- the written word as a signed value clamped to -127..127
  function clamp127(word : std_logic_vector(15 downto 0)) return std_logic_vector is
    variable v_v : integer;
  begin
    v_v := to_integer(signed(to_01(word)));
    if v_v > 127 then
      v_v := 127;
    elsif v_v < -127 then
      v_v := -127;
    end if;
    return std_logic_vector(to_signed(v_v, 16));
  end function clamp127;

  function dist_or_off(enabled : std_logic; dist : std_logic_vector(15 downto 0)) return std_logic_vector is
  begin
    if enabled = '1' then
      return to_x01(dist);
    end if;
    return NO_ECHO_c;
  end function dist_or_off;

  -- the registers' work at a rising clock edge (both processes below do it)
  procedure registers_edge(signal lvelcmd_s, rvelcmd_s             : out std_logic_vector(15 downto 0);
                           signal sonaren_s                        : out std_logic_vector(7 downto 0);
                           signal lpos_high_s, rpos_high_s         : out std_logic_vector(15 downto 0);
                           signal lpos_valid_s, rpos_valid_s       : out boolean) is
  begin
    if rstn_i = '0' then
      lvelcmd_s    <= (others => '0');
      rvelcmd_s    <= (others => '0');
      sonaren_s    <= (others => '0');
      lpos_valid_s <= false;
      rpos_valid_s <= false;
    elsif io_write_i = '1' then
      if cs_lvelcmd_i = '1' then
        lvelcmd_s <= clamp127(io_data_i);
      end if;
      if cs_rvelcmd_i = '1' then
        rvelcmd_s <= clamp127(io_data_i);
      end if;
      if cs_sonaren_i = '1' then
        sonaren_s <= to_01(io_data_i(7 downto 0));
      end if;
    else
      if cs_lposlow_i = '1' then
        lpos_high_s  <= lpos_i(31 downto 16);
        lpos_valid_s <= true;
      elsif cs_lposhigh_i = '1' then
        lpos_valid_s <= false;
      end if;
      if cs_rposlow_i = '1' then
        rpos_high_s  <= rpos_i(31 downto 16);
        rpos_valid_s <= true;
      elsif cs_rposhigh_i = '1' then
        rpos_valid_s <= false;
      end if;
    end if;
  end procedure registers_edge;
begin
  reading <= not io_write_i;

  clocked : if not SIM_EVENT_DRIVEN generate
    registers : process (clk_i)
    begin
      if rising_edge(clk_i) then
        registers_edge(lvelcmd, rvelcmd, sonaren, lpos_high_latched, rpos_high_latched,
                       lpos_latch_valid, rpos_latch_valid);
      end if;
    end process registers;
  end generate clocked;

  -- The same registers, awake only at the clock edges where they may change: while a
  -- chip select or the reset is active the process waits for the next rising edge;
  -- otherwise it sleeps until one is, then waits for the next rising edge (or takes this
  -- one when the enable rose in the very delta of the edge, as a clocked process would).
  event_driven : if SIM_EVENT_DRIVEN generate
    registers : process
      impure function active return boolean is
      begin
        return rstn_i = '0' or cs_lvelcmd_i = '1' or cs_rvelcmd_i = '1' or cs_sonaren_i = '1'
               or cs_lposlow_i = '1' or cs_lposhigh_i = '1' or cs_rposlow_i = '1' or cs_rposhigh_i = '1';
      end function active;
    begin
      if active then
        wait until rising_edge(clk_i);
      else
        wait on rstn_i, cs_lvelcmd_i, cs_rvelcmd_i, cs_sonaren_i, cs_lposlow_i, cs_lposhigh_i,
                cs_rposlow_i, cs_rposhigh_i until active;
        if not rising_edge(clk_i) then
          wait until rising_edge(clk_i);
        end if;
      end if;
      registers_edge(lvelcmd, rvelcmd, sonaren, lpos_high_latched, rpos_high_latched,
                     lpos_latch_valid, rpos_latch_valid);
    end process registers;
  end generate event_driven;

  lvelcmd_o <= lvelcmd;
  rvelcmd_o <= rvelcmd;
  sonaren_o <= sonaren;

  with cs_dist_i select dist_sel <=
    dist_or_off(sonaren(0), dist0_i) when "00000001",
    dist_or_off(sonaren(1), dist1_i) when "00000010",
    dist_or_off(sonaren(2), dist2_i) when "00000100",
    dist_or_off(sonaren(3), dist3_i) when "00001000",
    dist_or_off(sonaren(4), dist4_i) when "00010000",
    dist_or_off(sonaren(5), dist5_i) when "00100000",
    dist_or_off(sonaren(6), dist6_i) when "01000000",
    dist_or_off(sonaren(7), dist7_i) when "10000000",
    (others => '0') when others;

  read_mux : process (all)
  begin
    rvalid_o <= reading;
    if cs_lposlow_i = '1' then
      rdata_o <= to_x01(lpos_i(15 downto 0));
    elsif cs_lposhigh_i = '1' then
      if lpos_latch_valid then
        rdata_o <= to_x01(lpos_high_latched);
      else
        rdata_o <= to_x01(lpos_i(31 downto 16));
      end if;
    elsif cs_lvel_i = '1' then
      rdata_o <= to_x01(lvel_i);
    elsif cs_rposlow_i = '1' then
      rdata_o <= to_x01(rpos_i(15 downto 0));
    elsif cs_rposhigh_i = '1' then
      if rpos_latch_valid then
        rdata_o <= to_x01(rpos_high_latched);
      else
        rdata_o <= to_x01(rpos_i(31 downto 16));
      end if;
    elsif cs_rvel_i = '1' then
      rdata_o <= to_x01(rvel_i);
    elsif cs_dist_i /= "00000000" then
      rdata_o <= dist_sel;
    else
      rdata_o  <= (others => '0');
      rvalid_o <= '0';
    end if;
    if reading = '0' then
      rdata_o  <= (others => '0');
      rvalid_o <= '0';
    end if;
  end process read_mux;
end architecture rtl;
