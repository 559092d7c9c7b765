# The stack's background worker: one thread that runs pipelined jobs (ICP, map
# insertion) in submission order.
waco_module(waco_concurrency
  SOURCES src/background_worker.cpp
  DEPS Threads::Threads
  PRIVATE_DEPS waco_common)
