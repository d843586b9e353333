// A data race on purpose: test_tsan.py expects ThreadSanitizer to report it, which shows the
// tree is instrumented (a TSan run that could not see races would pass everything).
#include <thread>

int main() {
  static int counter = 0;
  std::thread a([] { for (int i = 0; i < 100000; ++i) ++counter; });
  std::thread b([] { for (int i = 0; i < 100000; ++i) ++counter; });
  a.join();
  b.join();
  return counter == 0;
}
