//! The RGB raster that every picture and plot is drawn into, its PNG encoding and decoding, and
//! the errors of the picture modules.

use std::io::Cursor;
use std::path::Path;

/// White, the background of every picture.
pub const WHITE: [u8; 3] = [255, 255, 255];

/// Problems drawing, encoding or writing pictures, plots and reports.
#[derive(Debug, thiserror::Error)]
pub enum PictureError {
    /// The operating system's error.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The error.
        source: std::io::Error,
    },
    /// PNG encoding or decoding failed.
    #[error("PNG: {0}")]
    Png(String),
    /// The plotting library failed to draw.
    #[error("drawing: {0}")]
    Drawing(String),
    /// The input cannot be drawn (what is wrong with it).
    #[error("{0}")]
    Invalid(String),
}

impl PictureError {
    pub(crate) fn io(path: &Path) -> impl FnOnce(std::io::Error) -> PictureError + '_ {
        move |source| PictureError::Io {
            path: path.display().to_string(),
            source,
        }
    }
}

/// An 8-bit RGB image, rows from the top, three bytes per pixel.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    width: u32,
    height: u32,
    data: Vec<u8>,
}

impl Image {
    /// An image of `width` x `height` pixels filled with `colour`.
    pub fn new(width: u32, height: u32, colour: [u8; 3]) -> Self {
        let n = width as usize * height as usize;
        let mut data = Vec::with_capacity(3 * n);
        for _ in 0..n {
            data.extend_from_slice(&colour);
        }
        Self {
            width,
            height,
            data,
        }
    }

    /// An image from its RGB bytes (`3 * width * height` of them, rows from the top).
    pub fn from_rgb(width: u32, height: u32, data: Vec<u8>) -> Result<Self, PictureError> {
        if data.len() != 3 * width as usize * height as usize {
            return Err(PictureError::Invalid(format!(
                "{} bytes for a {width} x {height} RGB image",
                data.len()
            )));
        }
        Ok(Self {
            width,
            height,
            data,
        })
    }

    /// Width, pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height, pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// The RGB bytes, rows from the top.
    pub fn data(&self) -> &[u8] {
        &self.data
    }

    /// The RGB bytes to draw into (plotters' bitmap backend takes them as its buffer).
    pub(crate) fn data_mut(&mut self) -> &mut [u8] {
        &mut self.data
    }

    fn index(&self, x: u32, y: u32) -> usize {
        3 * (y as usize * self.width as usize + x as usize)
    }

    /// The colour of pixel (`x`, `y`), from the top left.
    pub fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = self.index(x, y);
        [self.data[i], self.data[i + 1], self.data[i + 2]]
    }

    /// Sets pixel (`x`, `y`) to `colour`; pixels outside the image are ignored.
    pub fn set_pixel(&mut self, x: i64, y: i64, colour: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as u64) < self.width as u64 && (y as u64) < self.height as u64 {
            let i = self.index(x as u32, y as u32);
            self.data[i..i + 3].copy_from_slice(&colour);
        }
    }

    /// Mixes `colour` into pixel (`x`, `y`) with weight `alpha` in [0, 1] (text edges, lines);
    /// pixels outside the image are ignored.
    pub fn blend_pixel(&mut self, x: i64, y: i64, colour: [u8; 3], alpha: f32) {
        if x < 0 || y < 0 || x as u64 >= self.width as u64 || y as u64 >= self.height as u64 {
            return;
        }
        let a = alpha.clamp(0.0, 1.0);
        let i = self.index(x as u32, y as u32);
        for (c, &target) in colour.iter().enumerate() {
            let old = self.data[i + c] as f32;
            self.data[i + c] = (old + (target as f32 - old) * a).round() as u8;
        }
    }

    /// Fills the rectangle of pixels x in [`x0`, `x1`), y in [`y0`, `y1`), clipped to the image.
    pub fn fill_rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, colour: [u8; 3]) {
        let (x0, x1) = (x0.max(0), x1.min(self.width as i64));
        let (y0, y1) = (y0.max(0), y1.min(self.height as i64));
        for y in y0..y1 {
            for x in x0..x1 {
                self.set_pixel(x, y, colour);
            }
        }
    }

    /// Copies `other` into this image with its top left corner at (`x`, `y`), clipped.
    pub fn blit(&mut self, other: &Image, x: i64, y: i64) {
        for oy in 0..other.height {
            for ox in 0..other.width {
                self.set_pixel(x + ox as i64, y + oy as i64, other.pixel(ox, oy));
            }
        }
    }

    /// The part of the image of `width` x `height` pixels from (`x`, `y`), clipped to it.
    pub fn crop(&self, x: u32, y: u32, width: u32, height: u32) -> Image {
        let width = width.min(self.width.saturating_sub(x));
        let height = height.min(self.height.saturating_sub(y));
        let mut out = Image::new(width, height, WHITE);
        for oy in 0..height {
            for ox in 0..width {
                out.set_pixel(ox as i64, oy as i64, self.pixel(x + ox, y + oy));
            }
        }
        out
    }

    /// Number of pixels that are not `colour`.
    pub fn count_not(&self, colour: [u8; 3]) -> usize {
        self.data.chunks_exact(3).filter(|p| *p != colour).count()
    }

    /// The image as a PNG file's bytes (8-bit RGB).
    pub fn encode_png(&self) -> Result<Vec<u8>, PictureError> {
        let mut out = Vec::new();
        {
            let mut encoder = png::Encoder::new(&mut out, self.width, self.height);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder
                .write_header()
                .map_err(|e| PictureError::Png(e.to_string()))?;
            writer
                .write_image_data(&self.data)
                .map_err(|e| PictureError::Png(e.to_string()))?;
        }
        Ok(out)
    }

    /// Writes the image as a PNG file.
    pub fn save_png(&self, path: &Path) -> Result<(), PictureError> {
        std::fs::write(path, self.encode_png()?).map_err(PictureError::io(path))
    }

    /// An image from a PNG file's bytes (any 8- or 16-bit colour type; alpha is dropped,
    /// grey becomes RGB).
    pub fn decode_png(bytes: &[u8]) -> Result<Self, PictureError> {
        let png_error = |e: png::DecodingError| PictureError::Png(e.to_string());
        let mut decoder = png::Decoder::new(Cursor::new(bytes));
        decoder.set_transformations(png::Transformations::normalize_to_color8());
        let mut reader = decoder.read_info().map_err(png_error)?;
        let size = reader
            .output_buffer_size()
            .ok_or_else(|| PictureError::Png("image too large".into()))?;
        let mut buffer = vec![0u8; size];
        let info = reader.next_frame(&mut buffer).map_err(png_error)?;
        let channels = info.color_type.samples();
        let mut data = Vec::with_capacity(3 * info.width as usize * info.height as usize);
        for y in 0..info.height as usize {
            let row = &buffer[y * info.line_size..][..info.width as usize * channels];
            for p in row.chunks_exact(channels) {
                match channels {
                    1 | 2 => data.extend_from_slice(&[p[0], p[0], p[0]]),
                    _ => data.extend_from_slice(&p[..3]),
                }
            }
        }
        Self::from_rgb(info.width, info.height, data)
    }

    /// Reads a PNG file.
    pub fn read_png(path: &Path) -> Result<Self, PictureError> {
        Self::decode_png(&std::fs::read(path).map_err(PictureError::io(path))?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip() {
        let mut image = Image::new(7, 5, WHITE);
        image.set_pixel(3, 2, [10, 20, 30]);
        image.fill_rect(0, 4, 7, 9, [1, 2, 3]);
        let back = Image::decode_png(&image.encode_png().unwrap()).unwrap();
        assert_eq!(back, image);
        assert_eq!(back.count_not(WHITE), 8);
    }
}
