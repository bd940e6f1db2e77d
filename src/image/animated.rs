//! Animated previews of a clip's frames: GIF (the `gif` crate: colours quantised per frame with
//! NeuQuant) and APNG (the `png` crate: lossless, full alpha). Both loop forever and show each
//! frame for the time until the next one was sampled, so the preview plays at the clip's own
//! speed.
//!
//! Both are written frame by frame into any [`Write`] ([`GifWriter`], [`ApngWriter`]), so a long
//! clip never has all its frames in memory at once. A GIF frame's palette is its own (NeuQuant
//! over that frame's pixels, as the `image` crate's encoder does): quantising a frame depends on
//! nothing else, so [`GifFrame::new`] (the costly part, with the LZW compression) runs on many
//! frames in parallel and the writer only appends the results in order. [`encode_gif`] and
//! [`encode_apng`] encode frames already in memory the same way, to the same bytes.

use std::io::Write;

use super::io::Rgba;

/// Frames shown for no time (a single frame, or all frames at one moment) last this long.
pub const DEFAULT_DELAY_MS: u32 = 100;

/// GIF viewers draw delays under 20 ms as 100 ms; this is the shortest delay written.
const MIN_GIF_DELAY_MS: u32 = 20;

/// NeuQuant's sampling speed: gif's own default, a good quality for a fraction of speed 1's
/// time.
const GIF_SPEED: i32 = 10;

/// An animation that cannot be encoded.
#[derive(Debug, thiserror::Error)]
pub enum AnimatedError {
    /// No frames, frames of different sizes, or a side too large for the format.
    #[error("{0}")]
    Frames(&'static str),
    /// The GIF encoder failed (or its output could not be written).
    #[error("cannot encode the GIF")]
    Gif(#[source] gif::EncodingError),
    /// The PNG encoder failed (or its output could not be written).
    #[error("cannot encode the APNG")]
    Png(#[source] png::EncodingError),
}

/// How long each frame is shown, in milliseconds: the time to the next sampled time (the last
/// frame repeats the delay before it); [`DEFAULT_DELAY_MS`] when the times do not advance.
pub fn frame_delays_ms(times: &[f32]) -> Vec<u32> {
    let mut delays: Vec<u32> = times
        .windows(2)
        .map(|w| ((w[1] - w[0]).abs() * 1000.0).round().min(60_000.0) as u32)
        .collect();
    delays.push(delays.last().copied().unwrap_or(DEFAULT_DELAY_MS));
    for d in &mut delays {
        if *d == 0 {
            *d = DEFAULT_DELAY_MS;
        }
    }
    delays
}

fn check(frames: &[Rgba], delays_ms: &[u32], max_side: u32) -> Result<(u32, u32), AnimatedError> {
    let first = frames
        .first()
        .ok_or(AnimatedError::Frames("no frames to animate"))?;
    if frames.len() != delays_ms.len() {
        return Err(AnimatedError::Frames("one delay per frame is needed"));
    }
    if frames
        .iter()
        .any(|f| (f.width, f.height) != (first.width, first.height))
    {
        return Err(AnimatedError::Frames("the frames differ in size"));
    }
    check_side(first.width, first.height, max_side)?;
    Ok((first.width, first.height))
}

fn check_side(width: u32, height: u32, max_side: u32) -> Result<(), AnimatedError> {
    if width > max_side || height > max_side {
        return Err(AnimatedError::Frames(
            "the frames are too large for the format",
        ));
    }
    Ok(())
}

/// One frame of a GIF, quantised to its own palette and compressed, ready for
/// [`GifWriter::write`].
#[derive(Debug, Clone)]
pub struct GifFrame(gif::Frame<'static>);

impl GifFrame {
    /// Quantises `frame` (exactly when it has at most 256 colours, else with NeuQuant; any
    /// alpha but 0 is opaque) and compresses it, to be shown for `delay_ms` (at least 20 ms, in
    /// GIF's hundredths of a second). Depends on this frame alone.
    pub fn new(mut frame: Rgba, delay_ms: u32) -> Result<GifFrame, AnimatedError> {
        check_side(frame.width, frame.height, u16::MAX as u32)?;
        let (w, h) = (frame.width as u16, frame.height as u16);
        if frame.pixels.len() != w as usize * h as usize * 4 {
            return Err(AnimatedError::Frames(
                "a frame's buffer has the wrong length",
            ));
        }
        let mut f = gif::Frame::from_rgba_speed(w, h, &mut frame.pixels, GIF_SPEED);
        f.delay = (delay_ms.max(MIN_GIF_DELAY_MS) / 10)
            .try_into()
            .unwrap_or(u16::MAX);
        f.dispose = gif::DisposalMethod::Background;
        f.make_lzw_pre_encoded();
        Ok(GifFrame(f))
    }

    /// The frame's size in pixels.
    pub fn size(&self) -> (u32, u32) {
        (self.0.width as u32, self.0.height as u32)
    }
}

/// A looping GIF written frame by frame.
pub struct GifWriter<W: Write> {
    encoder: gif::Encoder<W>,
    size: (u32, u32),
}

impl<W: Write> GifWriter<W> {
    /// Starts a looping GIF of frames of `width` x `height` (each at most 65535) into `w`.
    pub fn new(w: W, width: u32, height: u32) -> Result<GifWriter<W>, AnimatedError> {
        check_side(width, height, u16::MAX as u32)?;
        let mut encoder =
            gif::Encoder::new(w, width as u16, height as u16, &[]).map_err(AnimatedError::Gif)?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .map_err(AnimatedError::Gif)?;
        Ok(GifWriter {
            encoder,
            size: (width, height),
        })
    }

    /// Appends `frame`, which must be of the GIF's size.
    pub fn write(&mut self, frame: &GifFrame) -> Result<(), AnimatedError> {
        if frame.size() != self.size {
            return Err(AnimatedError::Frames("the frames differ in size"));
        }
        self.encoder
            .write_lzw_pre_encoded_frame(&frame.0)
            .map_err(AnimatedError::Gif)
    }

    /// Ends the GIF and returns the writer.
    pub fn finish(self) -> Result<W, AnimatedError> {
        self.encoder.into_inner().map_err(AnimatedError::Gif)
    }
}

/// A looping APNG written frame by frame; the number of frames is fixed at the start (it is in
/// the file's header).
pub struct ApngWriter<W: Write> {
    writer: png::Writer<W>,
    size: (u32, u32),
    /// Frames announced and not written yet.
    left: u32,
}

impl<W: Write> ApngWriter<W> {
    /// Starts a looping APNG of `frames` frames of `width` x `height` into `w`.
    pub fn new(w: W, width: u32, height: u32, frames: u32) -> Result<ApngWriter<W>, AnimatedError> {
        if frames == 0 {
            return Err(AnimatedError::Frames("no frames to animate"));
        }
        let mut encoder = png::Encoder::new(w, width, height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder
            .set_animated(frames, 0)
            .map_err(AnimatedError::Png)?;
        let writer = encoder.write_header().map_err(AnimatedError::Png)?;
        Ok(ApngWriter {
            writer,
            size: (width, height),
            left: frames,
        })
    }

    /// Appends `frame`, which must be of the APNG's size, shown for `delay_ms` (at most 65535).
    pub fn write(&mut self, frame: &Rgba, delay_ms: u32) -> Result<(), AnimatedError> {
        if (frame.width, frame.height) != self.size {
            return Err(AnimatedError::Frames("the frames differ in size"));
        }
        if self.left == 0 {
            return Err(AnimatedError::Frames("more frames than announced"));
        }
        self.left -= 1;
        self.writer
            .set_frame_delay(delay_ms.min(u16::MAX as u32) as u16, 1000)
            .map_err(AnimatedError::Png)?;
        self.writer
            .write_image_data(&frame.pixels)
            .map_err(AnimatedError::Png)
    }

    /// Ends the APNG (every frame announced must have been written).
    pub fn finish(self) -> Result<(), AnimatedError> {
        if self.left > 0 {
            return Err(AnimatedError::Frames("fewer frames than announced"));
        }
        self.writer.finish().map_err(AnimatedError::Png)
    }
}

/// A looping GIF of `frames`, each shown for its delay.
pub fn encode_gif(frames: &[Rgba], delays_ms: &[u32]) -> Result<Vec<u8>, AnimatedError> {
    let (w, h) = check(frames, delays_ms, u16::MAX as u32)?;
    let mut gif = GifWriter::new(Vec::new(), w, h)?;
    for (frame, &delay) in frames.iter().zip(delays_ms) {
        gif.write(&GifFrame::new(frame.clone(), delay)?)?;
    }
    gif.finish()
}

/// A looping APNG of `frames`, each shown for its delay.
pub fn encode_apng(frames: &[Rgba], delays_ms: &[u32]) -> Result<Vec<u8>, AnimatedError> {
    let (w, h) = check(frames, delays_ms, u32::MAX)?;
    let mut bytes = Vec::new();
    let mut apng = ApngWriter::new(&mut bytes, w, h, frames.len() as u32)?;
    for (frame, &delay) in frames.iter().zip(delays_ms) {
        apng.write(frame, delay)?;
    }
    apng.finish()?;
    Ok(bytes)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frames() -> Vec<Rgba> {
        (0..3)
            .map(|k| Rgba::solid(6, 4, [k * 100, 50, 200, 255]))
            .collect()
    }

    /// Frames with many colours (NeuQuant), a few (an exact palette), transparent and
    /// half-transparent pixels.
    fn varied_frames() -> Vec<Rgba> {
        (0..4u32)
            .map(|k| {
                let (w, h) = (37, 23);
                let mut f = Rgba::solid(w, h, [0; 4]);
                for (i, px) in f.pixels.chunks_exact_mut(4).enumerate() {
                    let (x, y) = (i as u32 % w, i as u32 / w);
                    let c = if k == 3 {
                        [(x / 8 * 60) as u8, 10, (y / 8 * 90) as u8, 255]
                    } else {
                        [
                            (x * 7 + k * 40) as u8,
                            (y * 11) as u8,
                            ((x * y) ^ k) as u8,
                            [255, 0, 128][((x + y + k) % 3) as usize],
                        ]
                    };
                    px.copy_from_slice(&c);
                }
                f
            })
            .collect()
    }

    /// The GIF encoding the project used before the frames were streamed (the `image` crate's
    /// encoder over all frames in memory): the streamed writer must give the same bytes.
    fn gif_by_image_crate(frames: &[Rgba], delays_ms: &[u32]) -> Vec<u8> {
        use ::image::codecs::gif::{GifEncoder, Repeat};
        use ::image::{Delay, Frame, RgbaImage};
        let mut bytes = Vec::new();
        {
            let mut encoder = GifEncoder::new_with_speed(&mut bytes, 10);
            encoder.set_repeat(Repeat::Infinite).unwrap();
            for (frame, &delay) in frames.iter().zip(delays_ms) {
                let buffer =
                    RgbaImage::from_raw(frame.width, frame.height, frame.pixels.clone()).unwrap();
                let delay = Delay::from_numer_denom_ms(delay.max(MIN_GIF_DELAY_MS), 1);
                encoder
                    .encode_frame(Frame::from_parts(buffer, 0, 0, delay))
                    .unwrap();
            }
        }
        bytes
    }

    #[test]
    fn the_streamed_gif_is_the_image_crates_gif_byte_for_byte() {
        let frames = varied_frames();
        for delays in [[250, 500, 500, 500], [0, 5, 333, 700_000]] {
            assert_eq!(
                encode_gif(&frames, &delays).unwrap(),
                gif_by_image_crate(&frames, &delays),
                "{delays:?}"
            );
        }
        // Frames quantised in any order (in parallel) and written in order: the same file.
        let mut quantised: Vec<(usize, GifFrame)> = frames
            .iter()
            .enumerate()
            .rev()
            .map(|(k, f)| (k, GifFrame::new(f.clone(), 100).unwrap()))
            .collect();
        quantised.sort_by_key(|(k, _)| *k);
        let mut gif = GifWriter::new(Vec::new(), 37, 23).unwrap();
        for (_, f) in &quantised {
            gif.write(f).unwrap();
        }
        assert_eq!(
            gif.finish().unwrap(),
            gif_by_image_crate(&frames, &[100; 4])
        );
        let mut small = GifWriter::new(Vec::new(), 36, 23).unwrap();
        assert!(
            small.write(&quantised[0].1).is_err(),
            "a frame of another size"
        );
    }

    #[test]
    fn the_streamed_apng_announces_and_holds_every_frame() {
        let frames = varied_frames();
        let bytes = encode_apng(&frames, &[10, 20, 30, 40]).unwrap();
        let mut streamed = Vec::new();
        let mut apng = ApngWriter::new(&mut streamed, 37, 23, 4).unwrap();
        for (f, d) in frames.iter().zip([10, 20, 30, 40]) {
            apng.write(f, d).unwrap();
        }
        apng.finish().unwrap();
        assert_eq!(streamed, bytes);
        // Fewer frames than announced is an error, not a short file.
        let mut short = ApngWriter::new(Vec::new(), 37, 23, 4).unwrap();
        short.write(&frames[0], 10).unwrap();
        assert!(short.finish().is_err());
        let mut long = ApngWriter::new(Vec::new(), 37, 23, 1).unwrap();
        long.write(&frames[0], 10).unwrap();
        assert!(long.write(&frames[1], 10).is_err());
        assert!(ApngWriter::new(Vec::new(), 37, 23, 0).is_err());
    }

    #[test]
    fn delays_follow_the_sampled_times() {
        assert_eq!(frame_delays_ms(&[0.0, 0.25, 0.75]), [250, 500, 500]);
        assert_eq!(frame_delays_ms(&[0.5]), [DEFAULT_DELAY_MS]);
        assert_eq!(frame_delays_ms(&[0.0, 0.0]), [DEFAULT_DELAY_MS; 2]);
    }

    #[test]
    fn gif_frames_decode_back_with_their_delays() {
        use ::image::AnimationDecoder;
        let bytes = encode_gif(&frames(), &[250, 500, 500]).unwrap();
        let decoder = ::image::codecs::gif::GifDecoder::new(std::io::Cursor::new(bytes)).unwrap();
        let decoded: Vec<::image::Frame> = decoder.into_frames().collect_frames().unwrap();
        assert_eq!(decoded.len(), 3);
        let (num, den) = decoded[1].delay().numer_denom_ms();
        assert_eq!(num / den, 500);
        // Solid colours survive quantisation to within a few levels.
        let px = decoded[2].buffer().get_pixel(3, 2).0;
        assert!(
            px[0].abs_diff(200) <= 4 && px[2].abs_diff(200) <= 4,
            "{px:?}"
        );
    }

    #[test]
    fn apng_frames_decode_back_losslessly() {
        let bytes = encode_apng(&frames(), &[250, 500, 500]).unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = decoder.read_info().unwrap();
        let actl = reader.info().animation_control.unwrap();
        assert_eq!((actl.num_frames, actl.num_plays), (3, 0));
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        for k in 0..3 {
            reader.next_frame(&mut buf).unwrap();
            let fc = reader.info().frame_control.unwrap();
            assert_eq!((fc.delay_num, fc.delay_den), ([250, 500, 500][k], 1000));
            assert_eq!(&buf[..4], &[k as u8 * 100, 50, 200, 255]);
        }
        assert!(encode_apng(&[], &[]).is_err());
    }
}
