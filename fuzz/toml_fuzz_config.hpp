#pragma once
// Force-included (-include) into the fuzz build of the engine when toml++ is
// compiled from its headers. Debian's libtomlplusplus.so, which demix links in
// production, is built with g++ and NDEBUG, so toml++'s internal TOML_ASSERT and
// TOML_ASSERT_ASSUME checks do nothing there. Their debug form aborts on inputs
// that the release library turns into an ordinary parse_error (toml++ 3.3.0:
// "[[=" or "[[[1]]]" trip the precondition assert in parser::parse_key; fixed
// upstream after 3.3.0). Switching them off here makes the fuzzed parser behave
// like the one users run; ASan and UBSan still watch everything it does.
#define TOML_ASSERT(expr) static_assert(true)
