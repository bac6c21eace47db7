add_executable(flexframe_bench dae_bench.cpp)
target_link_libraries(flexframe_bench PRIVATE flexframe_models benchmark::benchmark benchmark::benchmark_main)
