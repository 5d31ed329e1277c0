"""Test benches and co-simulation glue: the only code that knows both GHDL/cocotb and the plant."""
