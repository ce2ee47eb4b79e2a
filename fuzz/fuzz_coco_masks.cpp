// Object masks in COCO-style JSON (a dataset or SAM's plain list of annotations; RLE masks,
// compressed or not, and polygons) through readCocoMasks, the reader the mask-file segmenter
// calls, for an image of a size the first bytes give; and the compressed-counts text decoder and
// the RLE decoder directly on the bytes. The reader takes a path: the bytes go to a file in
// /dev/shm.
#include "fuzz_support.h"
#include "segmentation/mask_formats.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = gw::fuzz::scratchPath("masks.json");
  gw::fuzz::Bytes in(data, size);
  const int width = 1 + in.byte() % 96, height = 1 + in.byte() % 64;
  const std::string text = in.rest();
  gw::fuzz::writeText(path, text);
  (void)gw::segmentation::readCocoMasks(path, width, height, "images/000000.png");
  (void)gw::segmentation::readCocoMasks(path, 640, 480, "");
  auto counts = gw::segmentation::decodeCocoCountsString(text);
  if (counts) (void)gw::segmentation::decodeCocoRle(*counts, height, width);
  return 0;
}
