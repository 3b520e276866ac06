// The 3DM-GX2 protocol in one include (wire.md §1): packets and their codecs, the
// stream parser, timer unwrapping, the device-to-host clock mapping and the
// conversion to the seam type ImuSample.
#pragma once

#include <fastrack/protocol/gx2_clock.hpp>
#include <fastrack/protocol/gx2_packet.hpp>
#include <fastrack/protocol/gx2_stream_parser.hpp>
