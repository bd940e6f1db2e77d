//! Animated previews of a clip's frames: GIF (the `image` crate's encoder, colours quantised
//! per frame with NeuQuant) and APNG (the `png` crate: lossless, full alpha). Both loop forever
//! and show each frame for the time until the next one was sampled, so the preview plays at the
//! clip's own speed.

use super::io::Rgba;

/// Frames shown for no time (a single frame, or all frames at one moment) last this long.
pub const DEFAULT_DELAY_MS: u32 = 100;

/// GIF viewers draw delays under 20 ms as 100 ms; this is the shortest delay written.
const MIN_GIF_DELAY_MS: u32 = 20;

/// An animation that cannot be encoded.
#[derive(Debug, thiserror::Error)]
pub enum AnimatedError {
    /// No frames, frames of different sizes, or a side too large for the format.
    #[error("{0}")]
    Frames(&'static str),
    /// The GIF encoder failed.
    #[error("cannot encode the GIF")]
    Gif(#[source] ::image::ImageError),
    /// The PNG encoder failed.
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
    if first.width > max_side || first.height > max_side {
        return Err(AnimatedError::Frames(
            "the frames are too large for the format",
        ));
    }
    Ok((first.width, first.height))
}

/// A looping GIF of `frames`, each shown for its delay.
pub fn encode_gif(frames: &[Rgba], delays_ms: &[u32]) -> Result<Vec<u8>, AnimatedError> {
    use ::image::codecs::gif::{GifEncoder, Repeat};
    use ::image::{Delay, Frame, RgbaImage};
    let (w, h) = check(frames, delays_ms, u16::MAX as u32)?;
    let mut bytes = Vec::new();
    {
        // Speed 10: gif's own default, a good quality for a fraction of speed 1's time.
        let mut encoder = GifEncoder::new_with_speed(&mut bytes, 10);
        encoder
            .set_repeat(Repeat::Infinite)
            .map_err(AnimatedError::Gif)?;
        for (frame, &delay) in frames.iter().zip(delays_ms) {
            let buffer = RgbaImage::from_raw(w, h, frame.pixels.clone()).ok_or(
                AnimatedError::Frames("a frame's buffer has the wrong length"),
            )?;
            let delay = Delay::from_numer_denom_ms(delay.max(MIN_GIF_DELAY_MS), 1);
            encoder
                .encode_frame(Frame::from_parts(buffer, 0, 0, delay))
                .map_err(AnimatedError::Gif)?;
        }
    }
    Ok(bytes)
}

/// A looping APNG of `frames`, each shown for its delay.
pub fn encode_apng(frames: &[Rgba], delays_ms: &[u32]) -> Result<Vec<u8>, AnimatedError> {
    let (w, h) = check(frames, delays_ms, u32::MAX)?;
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut bytes, w, h);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder
            .set_animated(frames.len() as u32, 0)
            .map_err(AnimatedError::Png)?;
        let mut writer = encoder.write_header().map_err(AnimatedError::Png)?;
        for (frame, &delay) in frames.iter().zip(delays_ms) {
            writer
                .set_frame_delay(delay.min(u16::MAX as u32) as u16, 1000)
                .map_err(AnimatedError::Png)?;
            writer
                .write_image_data(&frame.pixels)
                .map_err(AnimatedError::Png)?;
        }
        writer.finish().map_err(AnimatedError::Png)?;
    }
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
