# floe_ipopt_support: what makes Debian's Ipopt 3.11 fast on the planners'
# small NLPs. Each piece says why it exists in its header:
#   frontal_ldlt   a frontal LDL^T behind Ipopt's MA27 interface (MUMPS costs
#                  ~1 ms of fixed overhead per iteration on these systems);
#   ipopt_timers   Ipopt::CpuTime / SysTime without getrusage system calls;
#   small_alloc    a thread-caching operator new/delete for Ipopt's thousands
#                  of small allocations per solve (floe_small_alloc, objects
#                  so that an executable linking it always gets it).
add_library(floe_ipopt_support frontal_ldlt.cpp ipopt_timers.cpp)
target_include_directories(floe_ipopt_support PUBLIC ${FLOE_SOURCE_DIR}/include)
target_link_libraries(floe_ipopt_support PUBLIC PkgConfig::IPOPT PRIVATE floe_warnings)

add_library(floe_small_alloc OBJECT small_alloc.cpp)
target_link_libraries(floe_small_alloc PRIVATE floe_warnings)
