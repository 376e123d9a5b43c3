// Image files (PNG, JPG, ...) through OpenCV imgcodecs, kept out of this header.
//
// Every reader verifies the file's container before it decodes anything: PNG (signature, every
// chunk inside the file with its CRC, IHDR first, IDAT, IEND) and JPEG (SOI, every marker segment
// inside the file, a frame header, the scan data ending in an EOI marker). A file that fails is a
// kParseError naming the file and what is wrong, so a truncated or corrupt image never reaches
// libpng / libjpeg (which would print their own warning and hand back a partly grey image). A
// decoder that returns nothing is an error naming the file too. Valid files decode exactly as
// cv::imread decodes them (the same decoder, from the file's bytes).
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "semslam/core/image.h"
#include "semslam/core/status.h"

namespace semslam::io {

// What an image file's header says (nothing decoded).
struct ImageFileInfo {
  std::string format;  // "png", "jpeg", "pfm", or "" (another format: not verified, left to OpenCV)
  int width = 0, height = 0;
  int channels = 0;   // samples per pixel as stored (PNG palette: 1; JPEG: components)
  int bit_depth = 0;  // bits per sample (PNG 1..16, JPEG 8 or 12)
  bool palette = false;
};

// Verifies the container of `bytes` (a PNG, JPEG or PFM file's content) and returns its header; `name`
// is the file named in errors. Bytes in neither format give an empty `format` (not an error).
Expected<ImageFileInfo> InspectImageBytes(std::string_view bytes, const std::string& name);
// Reads the file and verifies it as InspectImageBytes does (a cheap check: no pixel is decoded);
// a file in no format OpenCV reads is a kParseError here.
Expected<ImageFileInfo> InspectImageFile(const std::filesystem::path& path);
// Whether `info` is a 16-bit single-channel PNG or a single-channel PFM (float metres; of width x
// height when both are > 0): the error
// (kInvalidArgument) names `path`, what it holds and what was expected, e.g. "d.png: 8-bit image,
// expected 16-bit depth (CV_16U) of 640x480". An `info` without a parsed header (another format)
// passes: ReadRawDepthPng checks the decoded image instead.
Status CheckDepthFormat(const std::filesystem::path& path, const ImageFileInfo& info, int width = 0, int height = 0);

// Colour image as RGB (converted from BGR / grey / BGRA). Error names the file.
Expected<ColorImage> ReadColorImage(const std::filesystem::path& path);
// 8-bit grey (colour files converted).
Expected<GrayImage> ReadGrayImage(const std::filesystem::path& path);
// 16-bit single-channel PNG (error if the file is not 16-bit one channel, or, when width and
// height are > 0, not of that size: CheckDepthFormat on the header before decoding, and the
// decoded image again).
Expected<RawDepthImage> ReadRawDepthPng(const std::filesystem::path& path, int width = 0, int height = 0);
// Depth in metres: raw / units_per_metre, with 0 and `invalid_raw` values invalid.
Expected<DepthImage> ReadDepthPng(const std::filesystem::path& path, double units_per_metre,
                                  const std::vector<uint16_t>& invalid_raw = {0, 65535});
// Depth in metres from a single-channel PFM (mvs_depth's depth/<frame>.pfm, the float format of MVS
// tools): an error naming the file when it is not a single-channel PFM or, when width and height
// are > 0, not of that size; values that are not finite or not > 0 are invalid (0).
Expected<DepthImage> ReadDepthPfm(const std::filesystem::path& path, int width = 0, int height = 0);
Expected<LabelImage> ReadLabelPng(const std::filesystem::path& path);

// Atomic writes. The format follows the extension (.png, .jpg). The image is encoded in memory
// (cv::imencode, the bytes cv::imwrite would write) and written to a temporary file beside `path`
// that is renamed into place: an encoder failure or a failed write (disk full, file size limit)
// is a kIoError naming `path` and leaves no file at `path`; an extension without an encoder is
// kInvalidArgument.
Status WriteColorImage(const std::filesystem::path& path, const ColorImage& rgb);
Status WriteGrayImage(const std::filesystem::path& path, const GrayImage& gray);
Status WriteRawDepthPng(const std::filesystem::path& path, const RawDepthImage& raw);
Status WriteDepthPng(const std::filesystem::path& path, const DepthImage& depth, double units_per_metre);
Status WriteLabelPng(const std::filesystem::path& path, const LabelImage& labels);
// Float image as PFM (portable float map, little-endian, bottom-up rows as the format defines).
Status WriteFloatPfm(const std::filesystem::path& path, const Image<float>& image);
Expected<Image<float>> ReadFloatPfm(const std::filesystem::path& path);

}  // namespace semslam::io
