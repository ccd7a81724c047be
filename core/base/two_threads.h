// Two pieces of work at once on the machine's two cores (issue 19): `first` on the calling thread,
// `second` on a thread of its own, both finished when this returns. An exception of either is
// rethrown here once both are done (the first's if both throw), so nothing runs on after a failure
// and no thread is left behind.
#pragma once

#include <exception>
#include <thread>

namespace mm {

template <typename First, typename Second>
void on_two_threads(First&& first, Second&& second) {
  std::exception_ptr second_error;
  std::thread thread([&] {
    try {
      second();
    } catch (...) {
      second_error = std::current_exception();
    }
  });
  try {
    first();
  } catch (...) {
    thread.join();
    throw;
  }
  thread.join();
  if (second_error) std::rethrow_exception(second_error);
}

}  // namespace mm
