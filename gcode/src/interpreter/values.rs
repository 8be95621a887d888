//! Word values: a number within range, lengths in mm under G20/G21, the modal feed.

use crate::diagnostic::{Error, ErrorCode};
use crate::tokenizer::Word;

use super::dispatch::Params;
use super::motion::is_valid_feed;
use super::state::State;
use super::{Ctx, Interpreter, S_PER_MIN};

impl Interpreter {
    /// The value of an optional parameter; a bare letter is a bad number.
    pub(super) fn opt(
        &self,
        params: &Params<'_>,
        letter: u8,
        ctx: &Ctx<'_>,
    ) -> Result<Option<f64>, Error> {
        match params.get(letter) {
            None => Ok(None),
            Some(w) => self.value(w, ctx).map(Some),
        }
    }

    /// A number within [`Options::max_value`] (NaN is not).
    pub(super) fn in_range(&self, v: f64) -> bool {
        v.abs() <= self.options.max_value
    }

    /// The number of a word that is no length (S, P, T...), within [`Options::max_value`].
    pub(super) fn value(&self, w: &Word, ctx: &Ctx<'_>) -> Result<f64, Error> {
        self.value_in(w, 1.0, ctx)
    }

    /// The number of a word as written, whose value in mm (or mm/min) is `v · unit`: within
    /// [`Options::max_value`] after the conversion (the error's limit is in program units).
    pub(super) fn value_in(&self, w: &Word, unit: f64, ctx: &Ctx<'_>) -> Result<f64, Error> {
        let v = w
            .value
            .ok_or_else(|| ctx.err(w.column, ErrorCode::BadNumber).letter(w.letter))?;
        if self.in_range(v * unit) {
            Ok(v)
        } else {
            Err(ctx
                .err(w.column, ErrorCode::NumberOutOfRange)
                .letter(w.letter)
                .value(v)
                .limit(self.options.max_value / unit))
        }
    }

    /// A length parameter in mm (scaled under G20).
    pub(super) fn opt_mm(
        &self,
        st: &State,
        params: &Params<'_>,
        letter: u8,
        ctx: &Ctx<'_>,
    ) -> Result<Option<f64>, Error> {
        let unit = Self::unit(st);
        match params.get(letter) {
            None => Ok(None),
            Some(w) => Ok(Some(self.value_in(w, unit, ctx)? * unit)),
        }
    }

    /// Sets the modal feed from an F word, if any.
    pub(super) fn feed(
        &self,
        st: &mut State,
        params: &Params<'_>,
        ctx: &Ctx<'_>,
    ) -> Result<(), Error> {
        self.feed_word(st, params.get(b'F'), ctx)
    }

    /// Sets the modal feed from the F word `word`, if any.
    pub(super) fn feed_word(
        &self,
        st: &mut State,
        word: Option<&Word>,
        ctx: &Ctx<'_>,
    ) -> Result<(), Error> {
        if let Some(w) = word {
            let f = self.feed_value(w, Self::unit(st), ctx)?;
            Self::set_feed(st, f);
        }
        Ok(())
    }

    /// The value of an F word (program units per minute, `unit` mm each): within `max_value`
    /// in mm/min, and above zero.
    pub(super) fn feed_value(&self, w: &Word, unit: f64, ctx: &Ctx<'_>) -> Result<f64, Error> {
        let f = self.value_in(w, unit, ctx)?;
        if !is_valid_feed(f) {
            return Err(ctx
                .err(w.column, ErrorCode::NumberOutOfRange)
                .letter(b'F')
                .value(f)
                .limit(0.0));
        }
        Ok(f)
    }

    /// Sets the modal feed from a valid F value in program units per minute.
    pub(super) fn set_feed(st: &mut State, f: f64) {
        st.feed_mm_s = Some(f * Self::unit(st) / S_PER_MIN);
    }
}
