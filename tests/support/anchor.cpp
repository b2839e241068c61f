// Keeps easecam_test_support non-empty whatever else support/ holds.
namespace easecam::test {
int support_anchor();
int support_anchor() { return 0; }
}  // namespace easecam::test
