-- The AmigoBot wheels of the 2011 DE2bot (IO 0x80..0x8F): live encoder halves LPOS/RPOS,
-- velocity measurement LVEL/RVEL at 10 Hz, the command latches and one vel_control per wheel,
-- and the WATCHDOG line to the robot's motor board: it toggles at every velocity command
-- written, to either wheel (docs/robot-io.md, "The watchdog").
library ieee;
use ieee.std_logic_1164.all;
use ieee.numeric_std.all;

entity robot_io is
  port (
    clk_i       : in  std_logic;
    rstn_i      : in  std_logic;                      -- synchronous, active low (KEY0)
    rise_10hz_i : in  std_logic;                      -- one clock at each rising edge of 10 Hz
    cs_i        : in  std_logic;                      -- io_cycle and io_addr in 0x80..0x8F
    io_addr_i   : in  std_logic_vector(3 downto 0);   -- io_addr(3:0)
    io_write_i  : in  std_logic;
    io_data_i   : in  std_logic_vector(15 downto 0);
    rdata_o     : out std_logic_vector(15 downto 0);  -- x"0000" unless answering an IN
    lcount_i    : in  std_logic_vector(31 downto 0);  -- the plant's raw encoder counts
    rcount_i    : in  std_logic_vector(31 downto 0);
    lpwm_duty_o : out std_logic_vector(11 downto 0);
    rpwm_duty_o : out std_logic_vector(11 downto 0);
    lpwm_dir_o  : out std_logic;                      -- '1' = negative drive
    rpwm_dir_o  : out std_logic;
    lvelcmd_o   : out std_logic_vector(15 downto 0);  -- the raw latched words
    rvelcmd_o   : out std_logic_vector(15 downto 0);
    lvel_o      : out std_logic_vector(15 downto 0);  -- the LVEL/RVEL registers
    rvel_o      : out std_logic_vector(15 downto 0);
    watchdog_o  : out std_logic                       -- toggles at each write of LVELCMD or RVELCMD
  );
end entity robot_io;

architecture rtl of robot_io is
  signal lvelcmd_r, rvelcmd_r : std_logic_vector(15 downto 0) := (others => '0');
  signal lvel_r, rvel_r       : std_logic_vector(15 downto 0) := (others => '0');
  signal watchdog_r           : std_logic := '0';
  signal loffset_r, roffset_r : unsigned(31 downto 0) := (others => '0');  -- counts at the last reset
  signal lprev_r, rprev_r     : unsigned(31 downto 0) := (others => '0');  -- counts at the last 10 Hz edge

  -- floor(V / 64) of the 32-bit difference, as a 16-bit word
  function vel_word(now, prev : unsigned(31 downto 0)) return std_logic_vector is
    variable v_v : signed(31 downto 0);
  begin
    v_v := signed(now - prev);
    v_v := shift_right(v_v, 6);
    return std_logic_vector(v_v(15 downto 0));
  end function vel_word;

  function bit_of(b : boolean) return std_logic is
  begin
    if b then
      return '1';
    end if;
    return '0';
  end function bit_of;

  -- a position word: the count since the last reset, its low (high = false) or high half
  function pos_half(count : std_logic_vector(31 downto 0); offset : unsigned(31 downto 0);
                    high : boolean) return std_logic_vector is
    variable v_v : unsigned(31 downto 0);
  begin
    v_v := unsigned(count) - offset;
    if high then
      return std_logic_vector(v_v(31 downto 16));
    end if;
    return std_logic_vector(v_v(15 downto 0));
  end function pos_half;
begin
  registers : process (clk_i)
  begin
    if rising_edge(clk_i) then
      if rstn_i = '0' then
        lvelcmd_r <= (others => '0');
        rvelcmd_r <= (others => '0');
        watchdog_r <= '0';
        lvel_r    <= (others => '0');
        rvel_r    <= (others => '0');
        loffset_r <= unsigned(lcount_i);
        roffset_r <= unsigned(rcount_i);
        lprev_r   <= unsigned(lcount_i);
        rprev_r   <= unsigned(rcount_i);
      else
        -- the velocity of the window that ends at this 10 Hz edge: what the register takes
        -- and what the controllers act on at the same edge (docs/robot-io.md)
        if rise_10hz_i = '1' then
          lvel_r  <= vel_word(unsigned(lcount_i), lprev_r);
          rvel_r  <= vel_word(unsigned(rcount_i), rprev_r);
          lprev_r <= unsigned(lcount_i);
          rprev_r <= unsigned(rcount_i);
        end if;
        -- one test per register (for the Verilator engine each next value is then a plain
        -- hold-or-load); 0x83 and 0x8B differ in bit 3 alone
        if cs_i = '1' and io_write_i = '1' and io_addr_i = x"3" then
          lvelcmd_r <= io_data_i;
        end if;
        if cs_i = '1' and io_write_i = '1' and io_addr_i = x"B" then
          rvelcmd_r <= io_data_i;
        end if;
        watchdog_r <= watchdog_r xor (cs_i and io_write_i and bit_of(io_addr_i(2 downto 0) = "011"));
      end if;
    end if;
  end process registers;

  left_wheel : entity work.vel_control
    generic map (NEGATE_CMD => false)
    port map (clk_i => clk_i, rstn_i => rstn_i, rise_10hz_i => rise_10hz_i,
              velcmd_i => lvelcmd_r, count_i => lcount_i, prev_i => std_logic_vector(lprev_r),
              duty_o => lpwm_duty_o, dir_o => lpwm_dir_o, drive_o => open);

  right_wheel : entity work.vel_control
    generic map (NEGATE_CMD => true)
    port map (clk_i => clk_i, rstn_i => rstn_i, rise_10hz_i => rise_10hz_i,
              velcmd_i => rvelcmd_r, count_i => rcount_i, prev_i => std_logic_vector(rprev_r),
              duty_o => rpwm_duty_o, dir_o => rpwm_dir_o, drive_o => open);

  -- IN data: each word an expression used once, under the IN's tests (for the Verilator
  -- engine the multiplexer is then evaluated only during an IN to 0x80..0x8F, not at every
  -- clock); 0, 1, 2 the left wheel, 8, 9, A the right (io_addr(3)), the rest x"0000"
  read_mux : process (all)
  begin
    rdata_o <= (others => '0');
    if cs_i = '1' and io_write_i = '0' and io_addr_i(2) = '0' then
      if io_addr_i(1) = '1' then
        if io_addr_i(0) = '0' then                     -- LVEL / RVEL
          if io_addr_i(3) = '0' then
            rdata_o <= lvel_r;
          else
            rdata_o <= rvel_r;
          end if;
        end if;
      elsif io_addr_i(3) = '0' then                    -- LPOSLOW / LPOSHIGH
        if io_addr_i(0) = '0' then
          rdata_o <= pos_half(lcount_i, loffset_r, false);
        else
          rdata_o <= pos_half(lcount_i, loffset_r, true);
        end if;
      elsif io_addr_i(0) = '0' then                    -- RPOSLOW / RPOSHIGH
        rdata_o <= pos_half(rcount_i, roffset_r, false);
      else
        rdata_o <= pos_half(rcount_i, roffset_r, true);
      end if;
    end if;
  end process read_mux;

  lvelcmd_o <= lvelcmd_r;
  rvelcmd_o <= rvelcmd_r;
  lvel_o    <= lvel_r;
  rvel_o    <= rvel_r;
  watchdog_o <= watchdog_r;
end architecture rtl;
