#!/usr/bin/env bash
# Render the application icon (resources/icons/graspforge.svg) to the PNG sizes installed into the
# hicolor icon theme. The PNGs are committed; run this after editing the SVG.
# Needs rsvg-convert (Debian package librsvg2-bin; not needed to build or test).
set -euo pipefail
cd "$(dirname "$0")/../resources/icons"
for size in 16 22 24 32 48 64 128 256 512; do
  rsvg-convert --width "$size" --height "$size" graspforge.svg --output "graspforge-$size.png"
done
