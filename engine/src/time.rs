//! Epochs: a UTC date and time, as a scenario's `[orbit] epoch` gives it
//! (`2013-06-01T00:00:00Z`), and what the field needs of it: the days
//! from a calendar date, and the Earth rotation angle.
//!
//! Leap seconds are ignored and UT1 is taken as UTC: both move the Earth's
//! rotation angle by under a second of time (0.004 deg), well below what
//! the field model resolves.

use thiserror::Error;

use crate::constants::SECONDS_PER_DAY;

/// A UTC instant, held as seconds from 2000-01-01T12:00:00 (J2000).
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct Epoch {
    /// Seconds since J2000 (2000-01-01T12:00:00 UTC).
    pub seconds_since_j2000: f64,
}

/// Days from 1970-01-01 to the civil date (proleptic Gregorian), after
/// H. Hinnant's `days_from_civil`.
pub fn days_from_civil(year: i64, month: u32, day: u32) -> i64 {
    let y = if month <= 2 { year - 1 } else { year };
    let era = if y >= 0 { y } else { y - 399 } / 400;
    let yoe = y - era * 400;
    let mp = (month as i64 + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day as i64 - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    era * 146_097 + doe - 719_468
}

/// The years an epoch may name: the proleptic Gregorian calendar from
/// year 0 to 9999 (ISO 8601's four digits).
pub const EARLIEST_YEAR: i64 = 0;
/// See [`EARLIEST_YEAR`].
pub const LATEST_YEAR: i64 = 9999;

/// Why a text is not an epoch; each names the text.
#[derive(Clone, Debug, Error, PartialEq, Eq)]
pub enum EpochError {
    /// Not of the form of a date and time.
    #[error(
        "`{0}`: an epoch is a UTC date and time, YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ (or with an offset from UTC, +HH:MM)"
    )]
    Malformed(String),
    /// A year no field model or ephemeris reaches.
    #[error("`{0}`: the year must be within {EARLIEST_YEAR}..{LATEST_YEAR}")]
    Year(String),
    /// A month or day that does not exist (the 30th of February).
    #[error("`{0}`: no such date")]
    NoSuchDate(String),
    /// An hour, minute or second out of range.
    #[error("`{0}`: no such time of day")]
    NoSuchTime(String),
    /// A leap second (23:59:60), which a uniform time scale has no place for.
    #[error(
        "`{0}`: a leap second, which despin's time (UTC without leap seconds) does not hold; give 23:59:59 or the next day's 00:00:00"
    )]
    LeapSecond(String),
}

/// Days from 1970-01-01 to J2000's date, 2000-01-01.
const J2000_DAY: i64 = 10_957;

impl Epoch {
    /// The instant of a civil date and time of day (UTC).
    pub fn from_civil(year: i64, month: u32, day: u32, seconds_of_day: f64) -> Self {
        let days = (days_from_civil(year, month, day) - J2000_DAY) as f64;
        Epoch { seconds_since_j2000: days * SECONDS_PER_DAY + seconds_of_day - 43_200.0 }
    }

    /// Parses `YYYY-MM-DD`, `YYYY-MM-DDTHH:MM:SSZ` or with fractional
    /// seconds (`...:SS.sssZ`); the time is UTC (the `Z` may be left out),
    /// or local with its offset from UTC, as RFC 3339 writes it
    /// (`...:SS+02:00` is two hours before `...:SSZ`).
    pub fn parse(text: &str) -> Result<Self, EpochError> {
        let bad = || EpochError::Malformed(text.into());
        let t = text.trim();
        let (date, time) = match t.split_once(['T', 't', ' ']) {
            Some((d, tm)) => (d, Some(tm.strip_suffix(['Z', 'z']).unwrap_or(tm))),
            None => (t.strip_suffix('Z').unwrap_or(t), None),
        };
        // An offset from UTC: `+HH:MM` or `-HH:MM` after the time.
        let (time, offset_s) = match time.and_then(|tm| tm.rfind(['+', '-']).map(|at| tm.split_at(at))) {
            Some((tm, offset)) => {
                let (sign, hm) = offset.split_at(1);
                let (h, m) = hm.split_once(':').ok_or_else(bad)?;
                let (h, m): (u32, u32) = (h.parse().map_err(|_| bad())?, m.parse().map_err(|_| bad())?);
                if h > 23 || m > 59 || hm.len() != 5 {
                    return Err(bad());
                }
                let seconds = f64::from(h * 3600 + m * 60);
                (Some(tm), if sign == "+" { seconds } else { -seconds })
            }
            None => (time, 0.0),
        };
        let mut parts = date.split('-');
        let (Some(y), Some(m), Some(d), None) = (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(bad());
        };
        let year: i64 = y.parse().map_err(|_| bad())?;
        // Beyond these the day count overflows (and no field model or
        // ephemeris reaches them): refused here, before any arithmetic.
        if !(EARLIEST_YEAR..=LATEST_YEAR).contains(&year) {
            return Err(EpochError::Year(text.into()));
        }
        let month: u32 = m.parse().map_err(|_| bad())?;
        let day: u32 = d.parse().map_err(|_| bad())?;
        let leap = (year % 4 == 0 && year % 100 != 0) || year % 400 == 0;
        let days_in_month = [31, if leap { 29 } else { 28 }, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31];
        if !(1..=12).contains(&month) || day == 0 || day > days_in_month[month as usize - 1] {
            return Err(EpochError::NoSuchDate(text.into()));
        }
        let seconds = match time {
            None => 0.0,
            Some(tm) => {
                let mut hms = tm.split(':');
                let (Some(h), Some(mi), s, None) = (hms.next(), hms.next(), hms.next(), hms.next()) else {
                    return Err(bad());
                };
                let h: u32 = h.parse().map_err(|_| bad())?;
                let mi: u32 = mi.parse().map_err(|_| bad())?;
                let s: f64 = s.map_or(Ok(0.0), str::parse).map_err(|_| bad())?;
                if h == 23 && mi == 59 && (60.0..61.0).contains(&s) {
                    return Err(EpochError::LeapSecond(text.into()));
                }
                if h > 23 || mi > 59 || !(0.0..60.0).contains(&s) {
                    return Err(EpochError::NoSuchTime(text.into()));
                }
                f64::from(h) * 3600.0 + f64::from(mi) * 60.0 + s
            }
        };
        Ok(Epoch::from_civil(year, month, day, seconds - offset_s))
    }

    /// The Julian date (UTC).
    pub fn julian_date(&self) -> f64 {
        2_451_545.0 + self.seconds_since_j2000 / SECONDS_PER_DAY
    }

    /// The Earth rotation angle (IERS 2010, eq. 5.15), radians in [0, 2 pi):
    /// the angle from the celestial to the terrestrial intermediate origin,
    /// which turns an inertial longitude into a geographic one.
    pub fn earth_rotation_angle(&self) -> f64 {
        let du = self.seconds_since_j2000 / SECONDS_PER_DAY;
        let turns = 0.779_057_273_264_0 + 0.002_737_811_911_354_48 * du + du.fract();
        let turns = turns.rem_euclid(1.0);
        turns * std::f64::consts::TAU
    }

    /// This instant `seconds` later.
    pub fn plus_seconds(&self, seconds: f64) -> Self {
        Epoch { seconds_since_j2000: self.seconds_since_j2000 + seconds }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn civil_dates_count_days_as_the_calendar_does() {
        assert_eq!(days_from_civil(1970, 1, 1), 0);
        assert_eq!(days_from_civil(2000, 1, 1), J2000_DAY);
        assert_eq!(days_from_civil(2000, 3, 1) - days_from_civil(2000, 2, 1), 29);
        assert_eq!(days_from_civil(1900, 3, 1) - days_from_civil(1900, 2, 1), 28);
        assert_eq!(days_from_civil(2013, 6, 1), 15_857);
    }

    #[test]
    fn epochs_parse_and_refuse_what_is_not_a_date() {
        let e = Epoch::parse("2000-01-01T12:00:00Z").unwrap();
        assert_eq!(e.seconds_since_j2000, 0.0);
        assert_eq!(e.julian_date(), 2_451_545.0);
        let d = Epoch::parse("2013-06-01").unwrap();
        assert_eq!(d, Epoch::parse("2013-06-01T00:00:00Z").unwrap());
        assert_eq!(
            Epoch::parse("2013-06-01T06:30:00.5Z").unwrap().seconds_since_j2000 - d.seconds_since_j2000,
            23_400.5
        );
        for bad in
            ["2013-13-01", "2013-02-29", "2013-06", "June 1", "2013-06-01T25:00:00Z", "2013-06-01T10:61"]
        {
            assert!(Epoch::parse(bad).is_err(), "{bad}");
        }
        // An offset from UTC, as RFC 3339 (and TOML's offset date-time)
        // writes it: the same instant.
        let utc = Epoch::parse("2013-06-01T10:00:00Z").unwrap();
        for local in ["2013-06-01T12:00:00+02:00", "2013-06-01T05:30:00-04:30", "2013-06-01t10:00:00z"] {
            assert_eq!(Epoch::parse(local).unwrap(), utc, "{local}");
        }
        assert_eq!(Epoch::parse("2013-05-31T22:00:00-12:00").unwrap(), utc);
        for bad in [
            "2013-06-01T10:00:00+2",
            "2013-06-01T10:00:00+24:00",
            "2013-06-01T10:00:00+02:60",
            "2013-06-01-02:00",
        ] {
            assert!(Epoch::parse(bad).is_err(), "{bad}");
        }
        assert!(Epoch::parse("2012-02-29").is_ok());
        assert_eq!(Epoch::parse("2013-06-01T10:00").unwrap(), Epoch::parse("2013-06-01T10:00:00Z").unwrap());
        // A leap second is a real UTC time that despin's count of days has
        // no room for: said so, with what to give instead.
        let leap = Epoch::parse("2016-12-31T23:59:60Z").unwrap_err().to_string();
        assert!(leap.contains("a leap second") && leap.contains("give 23:59:59"), "{leap}");
        let late = Epoch::parse("2016-12-31T23:58:60Z").unwrap_err().to_string();
        assert!(late.ends_with("no such time of day"), "{late}");
    }

    #[test]
    fn a_year_outside_0_to_9999_is_refused_before_the_day_count_overflows() {
        // 9223372036854775807 made days_from_civil overflow (a wrong date in
        // release, a panic in debug).
        for text in ["9223372036854775807-06-01", "10000-01-01", "99999999999-12-31T00:00:00Z"] {
            let err = Epoch::parse(text).unwrap_err();
            assert!(err.to_string().contains("the year must be within 0..9999"), "{text}: {err}");
        }
        // The ends of the range are dates, a day apart from their neighbours.
        let last = Epoch::parse("9999-12-31").unwrap().seconds_since_j2000;
        let before = Epoch::parse("9999-12-30").unwrap().seconds_since_j2000;
        assert_eq!(last - before, 86_400.0);
        assert!(Epoch::parse("0000-03-01").is_ok());
    }

    #[test]
    fn the_earth_rotation_angle_turns_once_per_sidereal_day() {
        // At J2000.0 the angle is 0.7790572732640 turns (IERS 2010).
        let e = Epoch::parse("2000-01-01T12:00:00Z").unwrap();
        assert!((e.earth_rotation_angle() - 0.779_057_273_264 * std::f64::consts::TAU).abs() < 1e-12);
        // One sidereal day (86164.0905 s) later, the same angle.
        let later = e.plus_seconds(86_164.090_5);
        let d = (later.earth_rotation_angle() - e.earth_rotation_angle()).abs();
        assert!(d < 1e-6 || (std::f64::consts::TAU - d) < 1e-6, "{d}");
        // Its rate is the engine's omega_E.
        let rate = (e.plus_seconds(1.0).earth_rotation_angle() - e.earth_rotation_angle()) / 1.0;
        assert!((rate - crate::constants::EARTH_ROTATION_RAD_S).abs() < 1e-10, "{rate}");
    }
}
