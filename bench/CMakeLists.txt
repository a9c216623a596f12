rq_add_benchmark(bench_signal SOURCES bench_signal.cpp LIBS rubblequake::diffusion)
