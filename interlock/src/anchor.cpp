#include <fastrack/fusion/types.hpp>
