// A shared library that is not a plugin: it exports no manifest symbol.
extern "C" __attribute__((visibility("default"))) int gibbsflock_not_a_plugin() { return 42; }
