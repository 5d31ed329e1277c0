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
// Built without VM_COCOTB (the bare bench) there is no VPI: the clock runs
// until +stop_ps and the run reports its cycles on stdout.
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

// The model's own evaluation (what Vtop::eval() runs between its bookkeeping: a
// deleter sweep and a message-queue flush, each taking a mutex, on every edge
// of the board). The clock loops call it directly for every edge after the first
// eval(): the design has no dynamic objects and runs on this one thread, so
// there is nothing to sweep or flush. Verilator 5 names it <prefix>___024root___eval.
class Vtop___024root;
void Vtop___024root___eval(Vtop___024root* vlSelf);
static inline void eval_edge(Vtop* top) { Vtop___024root___eval(top->rootp); }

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

#ifdef VM_COCOTB
extern "C" {
void vlog_startup_routines_bootstrap(void);
}

static inline void settle_value_callbacks() {
    bool again = VerilatedVpi::callValueCbs();
    while (again) again = VerilatedVpi::callValueCbs();
}

static void wrap_up() { VerilatedVpi::callCbs(cbEndOfSimulation); }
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
#else
#if VM_TRACE
    Verilated::traceEverOn(true);
    VerilatedVcdC* tfp = new VerilatedVcdC;
    top->trace(tfp, 99);
    tfp->open("dump.vcd");
#endif
    top->eval();
    uint64_t t = clk.next();
    while (t < stop_ps && !Verilated::gotFinish()) {
        main_time = t;
        ctx->time(t);
        top->clk = !(clk.k & 1);
        eval_edge(top.get());
#if VM_TRACE
        tfp->dump(t);
#endif
        clk.advance();
        t = clk.next();
    }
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
