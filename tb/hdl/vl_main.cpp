// vl_main.cpp: the Verilator engine's simulation loop (cocotb's verilator.cpp
// plus the board's clock, generated here so that no Python runs per clock).
//
// The top module has an input `clk`. Its period is 1 s / +clk_hz=<N> (a run-time
// plus-argument, so one build serves every clock), and rising edge e (e = 0, 1, ...)
// comes at (e + 0.5) periods, the falling one at (e + 1) periods, as GHDL's
// board_sim (time in ps, rounded down). Between two cocotb deadlines (timed
// callbacks: the plant's 5 ms steps) the clock edges are evaluated in a tight
// loop with no VPI work at all; at a deadline the loop does what cocotb's own
// verilator.cpp does. +stop_ps=<T> ends the run at T ps (a backstop).
// Built with VM_LINK (the co-simulation's engine, tb/cosim/verilator_engine.py) there
// is no VPI and no Python: this loop connects to the session's Unix socket (+link=),
// runs the clock for a whole plant step (+step_ps=) on its own and exchanges the
// plant's data once per step, the same messages as tb/cosim/top_session.py
// (tb/cosim/link.py; the view goes as raw port values, kind VIEW_RAW).
// Built with neither (the bare bench) the clock runs until +stop_ps and the run
// reports its cycles on stdout.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "Vtop.h"
#include "verilated.h"
#ifdef VM_COCOTB
#include "verilated_vpi.h"
#endif
#if VM_TRACE
#include "verilated_vcd_c.h"
#endif

#ifdef VM_LINK
#include <cerrno>
#include <chrono>
#include <cstring>
#include <ctime>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>
#endif

// One edge: the model's public evaluation (Verilator's eval_step(), what eval() runs).
static inline void eval_edge(Vtop* top) { top->eval_step(); }

static uint64_t main_time = 0;  // ps
double sc_time_stamp() { return static_cast<double>(main_time); }

static uint64_t plus_u64(const char* name, uint64_t dflt) {
    std::string key = std::string(name) + "=";
    const char* m = Verilated::commandArgsPlusMatch(key.c_str());
    if (!m || !*m) return dflt;
    return std::strtoull(m + 1 + key.size(), nullptr, 10);
}

// edge k (k even: rising edge k/2; k odd: the falling edge after it) at
// floor((k + 1) * 1e12 / (2 * hz)) ps, kept as quotient and remainder (no division per edge)
struct Clock {
    uint64_t den, step_q, step_r;
    uint64_t k = 0, q, r;
    explicit Clock(uint64_t hz) : den(2 * hz), step_q(1000000000000ULL / den), step_r(1000000000000ULL % den) {
        q = step_q;
        r = step_r;
    }
    uint64_t next() const { return q; }
    // the edges from edge k on that come before `limit` (edge j is before it when
    // (j + 1) * 1e12 < limit * den)
    uint64_t edges_before(uint64_t limit) const {
        if (limit == 0) return 0;
        const uint64_t m = static_cast<uint64_t>((static_cast<unsigned __int128>(limit) * den - 1) / 1000000000000ULL);
        return m > k ? m - k : 0;
    }
    // edge k + n next (one division, where n calls of advance() would add n times)
    void skip(uint64_t n) {
        k += n;
        const unsigned __int128 at = static_cast<unsigned __int128>(k + 1) * 1000000000000ULL;
        q = static_cast<uint64_t>(at / den);
        r = static_cast<uint64_t>(at % den);
    }
    void advance() {
        ++k;
        q += step_q;
        r += step_r;
        if (r >= den) {
            r -= den;
            ++q;
        }
    }
};

// The clock edges before `limit`, from clk.next() on. With BOARD_BURST
// (tb/hdl/vl_board_sim.v) the model runs a burst of up to BURST_MAX board clocks in one
// evaluation (burst_i, then one toggle of `clk`), the falling edges' times skipped;
// else edge k of `clk` (rising for even k, falling for odd k), one evaluation each.
// Returns the time of the next edge (>= limit).
#ifdef BOARD_BURST
static const unsigned BURST_MAX = 1024;   // below Verilator's --converge-limit (tb/simulators/verilator.py)
static inline uint64_t run_edges(Vtop* top, Clock& clk, uint64_t limit) {
    // the board clocks whose rising edge (an even edge) comes before limit, in bursts
    uint64_t left = (clk.edges_before(limit) + 1) / 2;
    while (left) {
        const unsigned n = left < BURST_MAX ? static_cast<unsigned>(left) : BURST_MAX;
        left -= n;
        clk.skip(2 * (n - 1));
        main_time = clk.next();                    // the burst's last rising edge
        clk.skip(2);
        top->burst_i = n;
        top->clk = !top->clk;
        eval_edge(top);
    }
    return clk.next();
}
#else
static inline uint64_t run_edges(Vtop* top, Clock& clk, uint64_t limit) {
    uint64_t t = clk.next();
    while (t < limit) {
        main_time = t;
        top->clk = !(clk.k & 1);
        eval_edge(top);
        clk.advance();
        t = clk.next();
    }
    return t;
}
#endif

#ifdef VM_COCOTB
#ifdef BOARD_BURST
#error "the cocotb build evaluates both edges of the clock (no BOARD_BURST)"
#endif
extern "C" {
void vlog_startup_routines_bootstrap(void);
}

static inline void settle_value_callbacks() {
    bool again = VerilatedVpi::callValueCbs();
    while (again) again = VerilatedVpi::callValueCbs();
}

static void wrap_up() { VerilatedVpi::callCbs(cbEndOfSimulation); }
#endif


#ifdef VM_LINK
// ---------------------------------------------------------------- the link (tb/cosim/link.py)
static const size_t TO_SIM_SIZE = 32;     // <BII8HBIH
static const size_t FROM_SIM_SIZE = 34;   // <BHHhhHHBBHBHHIIHBB
static const size_t VIEW_RAW_SIZE = 46;   // <IH8B16s16s
enum { KIND_OUTPUTS = 0, KIND_VIEW = 1, KIND_END = 2, KIND_VIEW_RAW = 3 };

static std::string plus_str(const char* name) {
    std::string key = std::string(name) + "=";
    const char* m = Verilated::commandArgsPlusMatch(key.c_str());
    if (!m || !*m) return "";
    return std::string(m + 1 + key.size());
}

static void fail(const char* what) {
    std::fprintf(stderr, "vl_link: %s: %s\n", what, std::strerror(errno));
    std::exit(2);
}

static void send_all(int fd, const uint8_t* p, size_t n) {
    while (n) {
        ssize_t k = ::send(fd, p, n, 0);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) fail("send");
        p += k;
        n -= static_cast<size_t>(k);
    }
}

static bool recv_all(int fd, uint8_t* p, size_t n) {
    while (n) {
        ssize_t k = ::recv(fd, p, n, MSG_WAITALL);
        if (k < 0 && errno == EINTR) continue;
        if (k <= 0) return false;
        p += k;
        n -= static_cast<size_t>(k);
    }
    return true;
}

static inline uint32_t get_u32(const uint8_t* p) { uint32_t v; std::memcpy(&v, p, 4); return v; }
static inline uint16_t get_u16(const uint8_t* p) { uint16_t v; std::memcpy(&v, p, 2); return v; }
static inline uint8_t* put_u16(uint8_t* p, uint16_t v) { std::memcpy(p, &v, 2); return p + 2; }
static inline uint8_t* put_u32(uint8_t* p, uint32_t v) { std::memcpy(p, &v, 4); return p + 4; }

// TO_SIM: ended, then tb/cosim/link.py's INPUT_PORTS (LCOUNT, RCOUNT, ECHO0..7, KEYS, SWITCHES,
// DI) -> the input ports; false: the run ended (tests/unit/test_link_ports.py checks the offsets)
static bool apply_inputs(Vtop* top, const uint8_t* m) {
    if (m[0]) return false;
    top->lcount_i = get_u32(m + 1);
    top->rcount_i = get_u32(m + 5);
    top->echo0_ticks_i = get_u16(m + 9);
    top->echo1_ticks_i = get_u16(m + 11);
    top->echo2_ticks_i = get_u16(m + 13);
    top->echo3_ticks_i = get_u16(m + 15);
    top->echo4_ticks_i = get_u16(m + 17);
    top->echo5_ticks_i = get_u16(m + 19);
    top->echo6_ticks_i = get_u16(m + 21);
    top->echo7_ticks_i = get_u16(m + 23);
    top->key_i = m[25];
    top->sw_i = get_u32(m + 26);
    top->di_i = get_u16(m + 30);
    return true;
}

// a PWM's duty and direction as the signed drive FROM_SIM carries
static inline uint8_t* put_drive(uint8_t* p, int duty, int dir) {
    return put_u16(p, static_cast<uint16_t>(static_cast<int16_t>(dir ? -duty : duty)));
}

// FROM_SIM: kind and the board's outputs at the end of the step, in the order of
// tb/cosim/link.py's OUTPUT_FIELDS (tests/unit/test_link_ports.py checks it)
static uint8_t* put_outputs(uint8_t* p, uint8_t kind, const Vtop* top) {
    *p++ = kind;
    p = put_u16(p, top->lvelcmd_o);
    p = put_u16(p, top->rvelcmd_o);
    p = put_drive(p, top->lpwm_duty_o, top->lpwm_dir_o);
    p = put_drive(p, top->rpwm_duty_o, top->rpwm_dir_o);
    p = put_u16(p, top->lvel_o);
    p = put_u16(p, top->rvel_o);
    *p++ = top->sonaren_o;
    *p++ = top->sonar_sel_o;
    p = put_u16(p, top->sonar_phase_o);
    *p++ = top->sonar_active_o;
    p = put_u16(p, top->sonar_pings_o);
    p = put_u16(p, top->watchdog_toggles_o);
    p = put_u32(p, top->io_unmapped_o);
    p = put_u32(p, top->io_first_edge_o);
    p = put_u16(p, top->io_first_pc_o);
    *p++ = top->io_first_addr_o;
    *p++ = top->io_first_out_o;
    return p;
}

// the IO-access monitor's table (+io_mapped=<64 hex digits>, tb/cosim/io_monitor.py
// UnmappedIo.mapped_hex: bit a = a device at IO address a); false if malformed
static bool set_io_mapped(Vtop* top, const std::string& hex) {
    if (hex.size() != 64) return false;
    for (int w = 0; w < 8; ++w) {                   // word w = bits 32w+31 .. 32w, the last 8 digits first
        const std::string digits = hex.substr(static_cast<size_t>(56 - 8 * w), 8);
        char* end = nullptr;
        const unsigned long v = std::strtoul(digits.c_str(), &end, 16);
        if (!end || *end) return false;
        top->io_mapped_i[w] = static_cast<uint32_t>(v);
    }
    return true;
}

// a 128-bit LCD line, character 0 (bits 127..120) first
static uint8_t* put_line(uint8_t* p, const VlWide<4>& w) {
    for (int c = 0; c < 16; ++c) {
        const int bit = 127 - 8 * c - 7;   // the character's lowest bit
        *p++ = static_cast<uint8_t>((w[bit / 32] >> (bit % 32)) & 0xFF);
    }
    return p;
}

// VIEW_RAW: LEDR, LEDG, HEX7..HEX0 segment bits, the LCD's two lines
static uint8_t* put_view(uint8_t* p, const Vtop* top) {
    p = put_u32(p, top->ledr_o);
    p = put_u16(p, top->ledg_o);
    const uint8_t seg[8] = {top->hex7_o, top->hex6_o, top->hex5_o, top->hex4_o,
                            top->hex3_o, top->hex2_o, top->hex1_o, top->hex0_o};
    std::memcpy(p, seg, 8);
    p += 8;
    p = put_line(p, top->lcd_line1_o);
    return put_line(p, top->lcd_line2_o);
}

static double cpu_seconds() {
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int link_main(Vtop* top, VerilatedContext* ctx, Clock& clk, uint64_t stop_ps) {
    const std::string path = plus_str("link");
    const uint64_t step_ps = plus_u64("step_ps", 5000000000ULL);
    const uint64_t view_every = plus_u64("view_every", 1);
    if (path.empty() || path.size() >= sizeof(sockaddr_un::sun_path) || !step_ps) {
        std::fprintf(stderr, "vl_link: needs +link=<socket> (shorter than %zu) and +step_ps=<N>\n",
                     sizeof(sockaddr_un::sun_path));
        return 2;
    }
    if (!set_io_mapped(top, plus_str("io_mapped"))) {
        std::fprintf(stderr, "vl_link: needs +io_mapped=<64 hex digits> (the IO monitor's table)\n");
        return 2;
    }
    const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0) fail("socket");
    sockaddr_un addr{};
    addr.sun_family = AF_UNIX;
    std::memcpy(addr.sun_path, path.c_str(), path.size() + 1);
    if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) fail("connect");

    uint8_t in[TO_SIM_SIZE];
    uint8_t out[FROM_SIM_SIZE + VIEW_RAW_SIZE + 16];
    const auto wall0 = std::chrono::steady_clock::now();
    if (!recv_all(fd, in, sizeof in)) fail("the first inputs");
    const bool running = apply_inputs(top, in);
    top->eval();                                    // time 0: initial blocks, the inputs
    uint64_t steps = 0, deadline = step_ps;
    uint8_t view[VIEW_RAW_SIZE], last_view[VIEW_RAW_SIZE];
    bool sent_view = false;
    double wall = 0.0;
    while (running) {
        // the clock edges of this plant step (an edge at the deadline comes after the exchange)
        const uint64_t limit = deadline < stop_ps ? deadline : stop_ps;
        run_edges(top, clk, limit);
        if (limit == stop_ps) break;
        main_time = deadline;
        ctx->time(main_time);
#ifdef BOARD_BURST
        // the outputs after the step's last clock into board_sim's ports (vl_board_sim.v)
        top->sample_i = !top->sample_i;
        eval_edge(top);
#endif
        // the outputs, and the view when the display changed (sampled every view_every steps)
        // (top_session sends the view when board_sim's count of display changes moved since
        // the last sample; the session records a view only when it differs from the last
        // one, so sending it when it differs from the last one sent is the same run)
        uint8_t* p = put_outputs(out, KIND_OUTPUTS, top);
        if (steps % view_every == 0) {
            put_view(view, top);
            if (!sent_view || std::memcmp(view, last_view, VIEW_RAW_SIZE) != 0) {
                out[0] = KIND_VIEW_RAW;
                std::memcpy(p, view, VIEW_RAW_SIZE);
                p += VIEW_RAW_SIZE;
                std::memcpy(last_view, view, VIEW_RAW_SIZE);
                sent_view = true;
            }
        }
        send_all(fd, out, static_cast<size_t>(p - out));
        top->io_step_i = !top->io_step_i;          // the IO monitor: the next step starts here
        ++steps;
        if (!recv_all(fd, in, sizeof in)) fail("the next inputs");
        if (!apply_inputs(top, in)) {              // the run ended with this step
            wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
            break;
        }
        deadline += step_ps;
    }
    top->final();
    std::printf("co-simulation: %llu steps, simulator CPU %.2f s, loop wall %.2f s\n",
                (unsigned long long)steps, cpu_seconds(), wall);
    std::fflush(stdout);
    uint8_t* p = out;
    *p++ = KIND_END;
    std::memset(p, 0, FROM_SIM_SIZE - 1);
    p += FROM_SIM_SIZE - 1;
    const double end_info[2] = {static_cast<double>(main_time) / 1000.0, wall};   // ns, s
    std::memcpy(p, end_info, sizeof end_info);
    p += sizeof end_info;
    send_all(fd, out, static_cast<size_t>(p - out));
    ::close(fd);
    return 0;
}
#endif

int main(int argc, char** argv) {
    Verilated::commandArgs(argc, argv);
    VerilatedContext* const ctx = Verilated::threadContextp();
    uint64_t hz = plus_u64("clk_hz", 100000);
    Clock clk(hz ? hz : 100000);
    const uint64_t stop_ps = plus_u64("stop_ps", UINT64_MAX);
    std::unique_ptr<Vtop> top(new Vtop(""));
    top->clk = 0;

#ifdef VM_COCOTB
    Verilated::fatalOnVpiError(false);
    vlog_startup_routines_bootstrap();
    Verilated::addExitCb([](void*) { wrap_up(); }, nullptr);
    VerilatedVpi::callCbs(cbStartOfSimulation);
    settle_value_callbacks();

    while (!Verilated::gotFinish()) {
        // the current time step, as cocotb's verilator.cpp
        do {
            do {
                top->eval_step();
                VerilatedVpi::clearEvalNeeded();
                VerilatedVpi::doInertialPuts();
                settle_value_callbacks();
            } while (VerilatedVpi::evalNeeded());
            VerilatedVpi::callCbs(cbReadWriteSynch);
            VerilatedVpi::doInertialPuts();
            settle_value_callbacks();
        } while (VerilatedVpi::evalNeeded());
        top->eval_end_step();
        VerilatedVpi::callCbs(cbReadOnlySynch);

        // the clock edges before the next cocotb deadline: no VPI work
        const uint64_t deadline = VerilatedVpi::cbNextDeadline();
        const uint64_t limit = deadline < stop_ps ? deadline : stop_ps;
        // (a value-change callback, e.g. cocotb's RisingEdge, hands the time step
        // back to the full loop; with none registered the check costs a lookup)
        uint64_t t = clk.next();
        bool woke = false;
        while (t < limit && !Verilated::gotFinish()) {
            main_time = t;
            ctx->time(t);
            top->clk = !(clk.k & 1);
            eval_edge(top.get());
            clk.advance();
            if (VerilatedVpi::callValueCbs()) {
                settle_value_callbacks();
                woke = true;
                break;
            }
            t = clk.next();
        }
        if (woke) continue;
        if (Verilated::gotFinish() || limit == stop_ps) break;
        main_time = deadline;
        ctx->time(main_time);
        VerilatedVpi::callCbs(cbNextSimTime);
        settle_value_callbacks();
        VerilatedVpi::callTimedCbs();
        settle_value_callbacks();
        if (clk.next() == main_time) {  // an edge at the deadline: after the callbacks, as in GHDL
            top->clk = !(clk.k & 1);
            clk.advance();
        }
    }
    top->final();
    wrap_up();
    return ctx->gotError() ? 1 : 0;
#elif defined(VM_LINK)
    return link_main(top.get(), ctx, clk, stop_ps);
#else
#if VM_TRACE
    Verilated::traceEverOn(true);
    VerilatedVcdC* tfp = new VerilatedVcdC;
    top->trace(tfp, 99);
    tfp->open("dump.vcd");
#endif
    top->eval();
#if VM_TRACE
    uint64_t t = clk.next();
    while (t < stop_ps && !Verilated::gotFinish()) {   // edge by edge, each dumped
        const uint64_t next = run_edges(top.get(), clk, t + 1);
        ctx->time(t);
        tfp->dump(t);
        t = next;
    }
#else
    run_edges(top.get(), clk, stop_ps);
#endif
    top->final();
#if VM_TRACE
    tfp->close();
#endif
    std::printf("vl_bare: clk_hz=%llu edges=%llu cycles=%llu end_ps=%llu\n",
                (unsigned long long)(clk.den / 2), (unsigned long long)clk.k,
                (unsigned long long)((clk.k + 1) / 2), (unsigned long long)main_time);
    return 0;
#endif
}
