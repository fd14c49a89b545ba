#pragma once
// What a render of a flight writes besides its frames.

#include "skyrelay/common/names.hpp"

namespace skyrelay::render {

/// mp4: H.264 through the ffmpeg program; none: PNG frames only.
enum class VideoFormat { mp4, none };

inline constexpr NameTable<VideoFormat, 2> kVideoFormatNames{
    {{"mp4", VideoFormat::mp4}, {"none", VideoFormat::none}}};

}  // namespace skyrelay::render
