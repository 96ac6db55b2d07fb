// Splitting a loop over [0, n) between two threads.
#pragma once
#include <cstdint>
#include <exception>
#include <system_error>
#include <thread>

namespace geodesia {

// Runs body(begin, end, half) on the two halves of [0, n) (half 0 and 1), the upper one on a
// second thread when n reaches min_parallel and the machine has two cores; else body(0, n, 0).
// The lower half's exception is rethrown first, so an error names the first bad item there.
template <class Body>
void for_halves(std::int64_t n, std::int64_t min_parallel, Body&& body) {
  if (n < min_parallel || std::thread::hardware_concurrency() < 2) {
    body(std::int64_t(0), n, 0);
    return;
  }
  const std::int64_t mid = n / 2;
  std::exception_ptr error[2];
  auto run = [&](int half, std::int64_t begin, std::int64_t end) {
    try {
      body(begin, end, half);
    } catch (...) {
      error[half] = std::current_exception();
    }
  };
  std::thread helper;
  try {
    helper = std::thread(run, 1, mid, n);
  } catch (const std::system_error&) {  // no second thread to be had
    body(std::int64_t(0), n, 0);
    return;
  }
  run(0, 0, mid);
  helper.join();
  for (const std::exception_ptr& e : error)
    if (e) std::rethrow_exception(e);
}

}  // namespace geodesia
