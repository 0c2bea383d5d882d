// A shared library that is not a driver plugin: it lacks the entry point.
extern "C" __attribute__((visibility("default"))) int laserbt_not_the_entry_point() { return 42; }
