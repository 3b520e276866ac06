// Anchor for the seam types; the fusion library's algorithms live beside it.
#include <fastrack/fusion/types.hpp>
