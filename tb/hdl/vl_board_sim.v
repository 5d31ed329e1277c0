// vl_board_sim.v: tb/hdl/board_sim.vhd for the Verilator engine, with the same ports, so
// the cocotb modules (tb/cosim/top_run.py, tb/cosim/top_session.py) drive it unchanged: the board
// (vl_board_core: de2_top, the echo time base and the echo model, converted by GHDL from
// rtl/ and tb/hdl/echo_model.vhd), the HD44780 model (tb/hdl/hd44780_model.vhd, converted by GHDL
// too: the same text as board_sim.vhd's) and the run counters. The
// clock `clk` comes from tb/hdl/vl_main.cpp (+clk_hz; rising edge e at (e + 0.5) periods,
// as board_sim's); the board's clock is `clk` gated by the run control, decided while
// `clk` is low, so it stops at the same edge as board_sim's (stop_en_i/stop_cycles_i).
// One build serves every clock and seed: the divider's configuration (CLK_HZ/10_000,
// CLK_HZ/10, DIVIDER_PHASE: rtl/timebase.vhd's RUNTIME_CFG) comes from +clk_hz (the same
// plus-argument as vl_main.cpp's clock) and +divider_phase, read before the first edge, and
// the program from +mem_hex; only BOARD_PROFILE is fixed when the design is converted.
//
// Built with BOARD_BURST and BOARD_EDGE = edge (the co-simulation's `link` build and
// the bare bench: tb/cosim/run_verilator.py), the model runs a burst of board clocks in
// one evaluation: the C++ loop writes the number of clocks to burst_i and toggles `clk`
// once; the board's clock `iclk` toggles that many times inside the evaluation (each
// toggle a rising edge of every register: Verilator's act/nba loop runs once per clock,
// so each clock sees the registers the one before it left). That build has no run
// control (stop_en_i is not read, the clock never stops: the co-simulation session needs
// none; a toggle of sample_i samples the outputs, below), cycles_o/instructions_o are the
// counts at the last toggle of sample_i (none in the co-simulation's link build, BOARD_LINK:
// its loop reads none), and lcd_frames_o and the memory's debug port are not built (no
// trigger of theirs in the act/nba loop).
`ifndef BOARD_EDGE
`define BOARD_EDGE posedge
`endif
`ifdef BOARD_BURST
// The BOARD_BURST builds' board_sim: the live board (board_live below, the same text) with
// its outputs sampled at each toggle of sample_i, which tb/hdl/vl_main.cpp toggles after
// a plant step's last clock, before it reads them: the values read are the same (the
// board's outputs after that clock), but the ports' copies, and the logic only they read
// (the 7-segment decoders, the drives' magnitudes), are evaluated once per step instead
// of at every board clock of a burst.
module board_sim (
    input  wire         clk,
`ifdef BOARD_BURST
    input  wire [15:0]  burst_i,      // the board clocks of the next toggle of clk (1 ..)
`endif
    input  wire [3:0]   key_i,
    input  wire [17:0]  sw_i,
    output wire [17:0]  ledr_o,
    output wire [8:0]   ledg_o,
    output wire [6:0]   hex0_o, hex1_o, hex2_o, hex3_o, hex4_o, hex5_o, hex6_o, hex7_o,
    output wire         lcd_on_o, lcd_rs_o, lcd_rw_o, lcd_en_o,
    output wire [7:0]   lcd_data_o,
    input  wire [10:0]  di_i,
    input  wire [31:0]  lcount_i, rcount_i,
    input  wire [15:0]  echo0_ticks_i, echo1_ticks_i, echo2_ticks_i, echo3_ticks_i,
    input  wire [15:0]  echo4_ticks_i, echo5_ticks_i, echo6_ticks_i, echo7_ticks_i,
    output wire [2:0]   sonar_sel_o,
    output wire         sonar_init_o,
    output wire [11:0]  lpwm_duty_o,
    output wire         lpwm_dir_o,
    output wire [11:0]  rpwm_duty_o,
    output wire         rpwm_dir_o,
    output wire [15:0]  watchdog_toggles_o,
    output wire [15:0]  lvelcmd_o, rvelcmd_o, lvel_o, rvel_o,
    output wire [7:0]   sonaren_o,
    output wire [8:0]   sonar_phase_o,
    output wire         sonar_active_o,
    output wire [15:0]  sonar_pings_o,
    output wire         rstn_o,
    output wire [9:0]   pc_o,
    output wire [15:0]  ac_o, ir_o,
    output wire         fetch_o, halt_o,
    input  wire         dbg_clk_i,
    input  wire [9:0]   dbg_addr_i,
    output wire [15:0]  dbg_data_o,
    output wire [127:0] lcd_line1_o, lcd_line2_o,
    output wire [15:0]  lcd_frames_o,
    output wire [31:0]  lcd_writes_o,
    output wire [15:0]  lcd_violations_o,
    output wire [15:0]  view_changes_o,
    input  wire [255:0] io_mapped_i,  // the IO-access monitor (tb/hdl/io_access_monitor.vhd, in the core)
    input  wire         io_step_i,
    output wire [31:0]  io_unmapped_o, io_first_edge_o,
    output wire [9:0]   io_first_pc_o,
    output wire [7:0]   io_first_addr_o,
    output wire         io_first_out_o,
    output wire [31:0]  cycles_o,
    output wire [31:0]  instructions_o,
    input  wire         sample_i,
    input  wire         stop_en_i,
    input  wire [31:0]  stop_cycles_i,
    output wire         stopped_o,
    output wire         done_o
);
  wire [17:0]  ledr_w;
  wire [8:0]   ledg_w;
  wire [6:0]   hex0_w, hex1_w, hex2_w, hex3_w, hex4_w, hex5_w, hex6_w, hex7_w;
  wire         lcd_rs_w, lcd_en_w, sonar_init_w, lpwm_dir_w, rpwm_dir_w, sonar_active_w;
  wire         rstn_w, fetch_w, halt_w, done_w;
  wire [7:0]   lcd_data_w, sonaren_w;
  wire [2:0]   sonar_sel_w;
  wire [11:0]  lpwm_duty_w, rpwm_duty_w;
  wire [15:0]  watchdog_toggles_w, lvelcmd_w, rvelcmd_w, lvel_w, rvel_w, sonar_pings_w, ac_w, ir_w;
  wire [15:0]  lcd_frames_w;
  wire [8:0]   sonar_phase_w;
  wire [9:0]   pc_w;
  wire [127:0] lcd_line1_w, lcd_line2_w;
  wire [31:0]  lcd_writes_w, cycles_w, instructions_w;
  wire [31:0]  io_unmapped_w, io_first_edge_w;
  wire [9:0]   io_first_pc_w;
  wire [7:0]   io_first_addr_w;
  wire         io_first_out_w;
  board_live live (.*,
    .ledr_o(ledr_w), .ledg_o(ledg_w), .hex0_o(hex0_w), .hex1_o(hex1_w), .hex2_o(hex2_w), .hex3_o(hex3_w),
    .hex4_o(hex4_w), .hex5_o(hex5_w), .hex6_o(hex6_w), .hex7_o(hex7_w), .lcd_rs_o(lcd_rs_w),
    .lcd_en_o(lcd_en_w), .lcd_data_o(lcd_data_w), .sonar_sel_o(sonar_sel_w), .sonar_init_o(sonar_init_w),
    .lpwm_duty_o(lpwm_duty_w), .lpwm_dir_o(lpwm_dir_w), .rpwm_duty_o(rpwm_duty_w), .rpwm_dir_o(rpwm_dir_w),
    .watchdog_toggles_o(watchdog_toggles_w), .lvelcmd_o(lvelcmd_w), .rvelcmd_o(rvelcmd_w), .lvel_o(lvel_w),
    .rvel_o(rvel_w), .sonaren_o(sonaren_w), .sonar_phase_o(sonar_phase_w), .sonar_active_o(sonar_active_w),
    .sonar_pings_o(sonar_pings_w), .rstn_o(rstn_w), .pc_o(pc_w), .ac_o(ac_w), .ir_o(ir_w), .fetch_o(fetch_w),
    .halt_o(halt_w), .lcd_line1_o(lcd_line1_w), .lcd_line2_o(lcd_line2_w), .lcd_frames_o(lcd_frames_w),
    .lcd_writes_o(lcd_writes_w), .cycles_o(cycles_w), .instructions_o(instructions_w), .done_o(done_w),
    .io_unmapped_o(io_unmapped_w), .io_first_edge_o(io_first_edge_w), .io_first_pc_o(io_first_pc_w),
    .io_first_addr_o(io_first_addr_w), .io_first_out_o(io_first_out_w));
  `define BOARD_SAMPLED {ledr_w, ledg_w, hex0_w, hex1_w, hex2_w, hex3_w, hex4_w, hex5_w, hex6_w, hex7_w, \
    lcd_rs_w, lcd_en_w, lcd_data_w, sonar_sel_w, sonar_init_w, lpwm_duty_w, lpwm_dir_w, rpwm_duty_w, \
    rpwm_dir_w, watchdog_toggles_w, lvelcmd_w, rvelcmd_w, lvel_w, rvel_w, sonaren_w, sonar_phase_w, \
    sonar_active_w, sonar_pings_w, rstn_w, pc_w, ac_w, ir_w, fetch_w, halt_w, lcd_line1_w, lcd_line2_w, \
    lcd_frames_w, lcd_writes_w, cycles_w, instructions_w, done_w, io_unmapped_w, io_first_edge_w, \
    io_first_pc_w, io_first_addr_w, io_first_out_w}
  reg [$bits(`BOARD_SAMPLED)-1:0] sampled = '0;
  always @(edge sample_i) sampled <= `BOARD_SAMPLED;
  assign {ledr_o, ledg_o, hex0_o, hex1_o, hex2_o, hex3_o, hex4_o, hex5_o, hex6_o, hex7_o,
    lcd_rs_o, lcd_en_o, lcd_data_o, sonar_sel_o, sonar_init_o, lpwm_duty_o, lpwm_dir_o, rpwm_duty_o,
    rpwm_dir_o, watchdog_toggles_o, lvelcmd_o, rvelcmd_o, lvel_o, rvel_o, sonaren_o, sonar_phase_o,
    sonar_active_o, sonar_pings_o, rstn_o, pc_o, ac_o, ir_o, fetch_o, halt_o, lcd_line1_o, lcd_line2_o,
    lcd_frames_o, lcd_writes_o, cycles_o, instructions_o, done_o, io_unmapped_o, io_first_edge_o,
    io_first_pc_o, io_first_addr_o, io_first_out_o} = sampled;
endmodule
`define BOARD_LIVE board_live
`else
`define BOARD_LIVE board_sim
`endif
module `BOARD_LIVE (
    input  wire         clk,
`ifdef BOARD_BURST
    input  wire [15:0]  burst_i,      // the board clocks of the next toggle of clk (1 ..)
`endif
    input  wire [3:0]   key_i,
    input  wire [17:0]  sw_i,
    output wire [17:0]  ledr_o,
    output wire [8:0]   ledg_o,
    output wire [6:0]   hex0_o, hex1_o, hex2_o, hex3_o, hex4_o, hex5_o, hex6_o, hex7_o,
    output wire         lcd_on_o, lcd_rs_o, lcd_rw_o, lcd_en_o,
    output wire [7:0]   lcd_data_o,
    input  wire [10:0]  di_i,
    input  wire [31:0]  lcount_i, rcount_i,
    input  wire [15:0]  echo0_ticks_i, echo1_ticks_i, echo2_ticks_i, echo3_ticks_i,
    input  wire [15:0]  echo4_ticks_i, echo5_ticks_i, echo6_ticks_i, echo7_ticks_i,
    output wire [2:0]   sonar_sel_o,
    output wire         sonar_init_o,
    output wire [11:0]  lpwm_duty_o,
    output wire         lpwm_dir_o,
    output wire [11:0]  rpwm_duty_o,
    output wire         rpwm_dir_o,
    output wire [15:0]  watchdog_toggles_o,
    output wire [15:0]  lvelcmd_o, rvelcmd_o, lvel_o, rvel_o,
    output wire [7:0]   sonaren_o,
    output wire [8:0]   sonar_phase_o,
    output wire         sonar_active_o,
    output wire [15:0]  sonar_pings_o,
    output wire         rstn_o,
    output wire [9:0]   pc_o,
    output wire [15:0]  ac_o, ir_o,
    output wire         fetch_o, halt_o,
    input  wire         dbg_clk_i,
    input  wire [9:0]   dbg_addr_i,
    output wire [15:0]  dbg_data_o,
    output wire [127:0] lcd_line1_o, lcd_line2_o,
    output wire [15:0]  lcd_frames_o,
    output wire [31:0]  lcd_writes_o,
    output wire [15:0]  lcd_violations_o,
    output wire [15:0]  view_changes_o,
    input  wire [255:0] io_mapped_i,  // the IO-access monitor (tb/hdl/io_access_monitor.vhd, in the core)
    input  wire         io_step_i,
    output wire [31:0]  io_unmapped_o, io_first_edge_o,
    output wire [9:0]   io_first_pc_o,
    output wire [7:0]   io_first_addr_o,
    output wire         io_first_out_o,
    output reg  [31:0]  cycles_o,
    output reg  [31:0]  instructions_o,
    input  wire         sample_i,
    input  wire         stop_en_i,
    input  wire [31:0]  stop_cycles_i,
    output wire         stopped_o,
    output wire         done_o
);
  // ------------------------------------------------------------ the divider's configuration
  // (a simulation input: the power-up state of the 2011 divider, which has no reset)
  reg [31:0] cfg_hz = 32'd100000, cfg_phase = 32'd0;
  reg [15:0] cfg_tick_clocks = 16'd10, cfg_tick_phase = 16'd0;
  reg [25:0] cfg_period_clocks = 26'd10000, cfg_phase_r = 26'd0;
  // the phase's targets (rtl/timebase.vhd's timebase_cfg_pkg, the same formulas), computed
  // here once: in the divider they were nets evaluated at every clock
  reg [15:0] cfg_tick_at = 16'd0;
  reg [25:0] cfg_rise_at = 26'd0, cfg_fall_at = 26'd5000;
  initial begin
    if (!$value$plusargs("clk_hz=%d", cfg_hz)) cfg_hz = 32'd100000;
    if (!$value$plusargs("divider_phase=%d", cfg_phase)) cfg_phase = 32'd0;
    cfg_tick_clocks = 16'(cfg_hz / 32'd10000);
    cfg_period_clocks = 26'(cfg_hz / 32'd10);
    cfg_phase_r = 26'(cfg_phase % (cfg_hz / 32'd10));
    cfg_tick_phase = 16'(cfg_phase_r % {10'd0, cfg_tick_clocks});
    cfg_tick_at = 16'((32'(cfg_tick_clocks) - 32'(cfg_tick_phase)) % 32'(cfg_tick_clocks));
    cfg_rise_at = 26'((32'(cfg_period_clocks) - 32'(cfg_phase_r)) % 32'(cfg_period_clocks));
    cfg_fall_at = 26'((32'(cfg_period_clocks) + 32'(cfg_period_clocks) / 32'd2 - 32'(cfg_phase_r))
                      % 32'(cfg_period_clocks));
  end

  // ------------------------------------------------------------ the board's clock
`ifndef BOARD_BURST
  reg  gate = 1'b1;                 // changes only while clk is low
  wire board_clk = clk & gate;
`else
  // a toggle of clk starts a burst of burst_i clocks, each an edge of iclk (no time passes
  // inside the evaluation; the C++ loop keeps the time and the step boundaries)
  reg        iclk = 1'b0;
  reg [15:0] burst_left = 16'd0;
  always @(edge clk) begin
    burst_left <= burst_i - 16'd1;
    iclk <= ~iclk;
  end
  always @(edge iclk) begin
    if (burst_left != 16'd0) begin
      burst_left <= burst_left - 16'd1;
      iclk <= ~iclk;
    end
  end
  wire board_clk = iclk;
`endif
  wire lcd_frame, watchdog;

  vl_board_core board (
    .clk_i(board_clk), .key_i(key_i), .sw_i(sw_i), .ledr_o(ledr_o), .ledg_o(ledg_o),
    .hex0_o(hex0_o), .hex1_o(hex1_o), .hex2_o(hex2_o), .hex3_o(hex3_o),
    .hex4_o(hex4_o), .hex5_o(hex5_o), .hex6_o(hex6_o), .hex7_o(hex7_o),
    .lcd_on_o(lcd_on_o), .lcd_rs_o(lcd_rs_o), .lcd_rw_o(lcd_rw_o), .lcd_en_o(lcd_en_o),
    .lcd_data_o(lcd_data_o), .di_i(di_i), .lcount_i(lcount_i), .rcount_i(rcount_i),
    .echo0_ticks_i(echo0_ticks_i), .echo1_ticks_i(echo1_ticks_i), .echo2_ticks_i(echo2_ticks_i),
    .echo3_ticks_i(echo3_ticks_i), .echo4_ticks_i(echo4_ticks_i), .echo5_ticks_i(echo5_ticks_i),
    .echo6_ticks_i(echo6_ticks_i), .echo7_ticks_i(echo7_ticks_i),
    .sonar_sel_o(sonar_sel_o), .sonar_init_o(sonar_init_o),
    .lpwm_duty_o(lpwm_duty_o), .lpwm_dir_o(lpwm_dir_o), .rpwm_duty_o(rpwm_duty_o), .rpwm_dir_o(rpwm_dir_o),
    .watchdog_o(watchdog), .lvelcmd_o(lvelcmd_o), .rvelcmd_o(rvelcmd_o), .lvel_o(lvel_o), .rvel_o(rvel_o),
    .sonaren_o(sonaren_o), .sonar_phase_o(sonar_phase_o), .sonar_active_o(sonar_active_o),
    .sonar_pings_o(sonar_pings_o), .rstn_o(rstn_o), .pc_o(pc_o), .ac_o(ac_o), .ir_o(ir_o),
    .fetch_o(fetch_o), .halt_o(halt_o), .dbg_clk_i(dbg_clk_i), .dbg_addr_i(dbg_addr_i),
    .dbg_data_o(dbg_data_o), .lcd_frame_o(lcd_frame),
    .io_mapped_i(io_mapped_i), .io_step_i(io_step_i), .io_unmapped_o(io_unmapped_o),
    .io_first_edge_o(io_first_edge_o), .io_first_pc_o(io_first_pc_o), .io_first_addr_o(io_first_addr_o),
    .io_first_out_o(io_first_out_o),
    .cfg_tick_clocks_i(cfg_tick_clocks), .cfg_period_clocks_i(cfg_period_clocks),
    .cfg_tick_at_i(cfg_tick_at), .cfg_rise_at_i(cfg_rise_at), .cfg_fall_at_i(cfg_fall_at));

  // The HD44780 model takes RS, RW and D at E's fall. Fed the board's pins themselves, its
  // next-state logic (the DDRAM's 128 write multiplexers, GHDL's netlist) reads nets of the
  // board's clock, and Verilator evaluates it at every board clock: half of the board's
  // work per clock at 12.5 MHz (callgrind, docs/verilator.md). It is fed instead copies of
  // the pins taken at each change of E, E's own copy with them: the model's E falls in the
  // same evaluation, one scheduling round after the pin, and sees RS/RW/D as they were at
  // that fall, as board_sim.vhd's model sees the pins; its logic now runs at E's changes
  // only.
  reg       lcd_en_m = 1'b0, lcd_rs_m = 1'b0, lcd_rw_m = 1'b0;
  reg [7:0] lcd_data_m = 8'd0;
  always @(edge lcd_en_o) begin
    lcd_en_m   <= lcd_en_o;
    lcd_rs_m   <= lcd_rs_o;
    lcd_rw_m   <= lcd_rw_o;
    lcd_data_m <= lcd_data_o;
  end

  hd44780_model lcd_module (
    .lcd_on_i(lcd_on_o), .lcd_rs_i(lcd_rs_m), .lcd_rw_i(lcd_rw_m), .lcd_en_i(lcd_en_m),
    .lcd_data_i(lcd_data_m), .line1_o(lcd_line1_o), .line2_o(lcd_line2_o),
    .writes_o(lcd_writes_o), .violations_o(lcd_violations_o));

  // ------------------------------------------------------------ LCD frames
  reg [15:0] frames = 16'd0;
`ifndef BOARD_BURST      // (the BOARD_BURST builds' loops read no frame count: no trigger for it)
  always @(posedge lcd_frame) frames <= frames + 16'd1;
`endif
  assign lcd_frames_o = frames;

  // ------------------------------------------------------------ WATCHDOG toggles
  // board_sim.vhd's watchdog_counter: the changes of the WATCHDOG line so far, at once
  // (combinational on the line) and each one counted (a register per clock)
  reg        watchdog_seen = 1'b0;
  reg [15:0] watchdog_count = 16'd0;
  always @(`BOARD_EDGE board_clk) begin
    if (watchdog != watchdog_seen) begin
      watchdog_seen <= watchdog;
      watchdog_count <= watchdog_count + 16'd1;
    end
  end
  assign watchdog_toggles_o = watchdog_count + {15'd0, watchdog != watchdog_seen};

  // ------------------------------------------------------------ changes of the view
  // view_changes_o moves at once when what a person sees changes (combinational on the
  // display), and keeps every change counted (a register per board clock). Not in the
  // BOARD_BURST builds (view_changes_o is 0): their C++ loop compares the display
  // ports themselves with the view it sent last (tb/hdl/vl_main.cpp).
`ifdef BOARD_BURST
  assign view_changes_o = 16'd0;
`else
  wire [375:0] view = {ledr_o, ledg_o, hex0_o, hex1_o, hex2_o, hex3_o, hex4_o, hex5_o, hex6_o, hex7_o,
                       lcd_line1_o, lcd_line2_o};
  reg  [375:0] view_seen = 376'd0;
  reg  [15:0]  view_count = 16'd1;
  always @(`BOARD_EDGE clk) begin
    if (view != view_seen) begin
      view_seen <= view;
      view_count <= view_count + 16'd1;
    end
  end
  assign view_changes_o = view_count + {15'd0, view != view_seen};
`endif

  // ------------------------------------------------------------ run control and counters
  // board_sim's clock process, step for step: at each falling edge of clk (time e periods)
  // first its falling-edge part (publish on a change of halt_o or sample_i), then its part
  // before the next rising edge (stop there, or count the clock that ends at it).
  reg [31:0] cyc = 32'd0, ins = 32'd0;
  reg running = 1'b0, stopped = 1'b0, done = 1'b0, halted = 1'b0, sample_q = 1'b0;
  initial begin
    cycles_o = 32'd0;
    instructions_o = 32'd0;
  end

  task count_clock;   // the clock that ends at the next rising edge
    begin
      if (rstn_o != 1'b1) begin
        if (running) begin
          running = 1'b0;
          cyc = 32'd0;
          ins = 32'd0;
          cycles_o = cyc;
          instructions_o = ins;
        end
      end else if (!halt_o && (running || fetch_o)) begin
        running = 1'b1;
        cyc = cyc + 32'd1;
        if (fetch_o) ins = ins + 32'd1;
      end
    end
  endtask

`ifndef BOARD_BURST
  // before the first rising edge (time half a period)
  initial count_clock;

  always @(negedge clk) begin
    // falling-edge part
    if (halt_o != halted || sample_i != sample_q) begin
      halted = halt_o;
      sample_q = sample_i;
      cycles_o = cyc;
      instructions_o = ins;
      if (halted) done = 1'b1;
      else if (!stopped) done = 1'b0;
    end
    // before the next rising edge
    if (stop_en_i && fetch_o && rstn_o && !halt_o && cyc >= stop_cycles_i) begin
      if (!stopped) begin
        stopped = 1'b1;
        done = 1'b1;
        cycles_o = cyc;
        instructions_o = ins;
      end
      gate = 1'b0;
    end else begin
      if (stopped) begin
        stopped = 1'b0;
        done = halt_o;
      end
      gate = 1'b1;
      count_clock;
    end
  end

  assign stopped_o = stopped;
  assign done_o = done;
`else
  // one event per clock: count the clock that ends at this edge from the values before it
  // (the bare bench prints the counts; the co-simulation's loop, BOARD_LINK, reads none)
`ifndef BOARD_LINK
  always @(edge iclk) begin
    count_clock;
    cycles_o = cyc;
    instructions_o = ins;
  end
`endif
  assign stopped_o = 1'b0;
  assign done_o = halt_o;
`endif
endmodule
