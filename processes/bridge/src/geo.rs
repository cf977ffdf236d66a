//! The local NED frame of a bridged run: WGS84 latitude / longitude to metres and back.
//!
//! The frame is UTM (the zone holding the origin, [`fairway_charts::projection`]) shifted so the
//! origin point lands on the configured `north_m, east_m`. With the origin's own UTM coordinates
//! there the positions are UTM, as the shipped scenarios and charts are; with `0, 0` the frame
//! is a local plane centred on the origin. Both the bridge and the emulator use this one mapping,
//! so a round trip is exact to the inverse's tolerance (well under a millimetre).

use fairway_charts::projection::UtmZone;
use fairway_scenario::check::{InvalidValue, Range};
use serde::{Deserialize, Serialize};

/// Where the local frame is on the Earth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GeoOrigin {
    /// Latitude of the origin point, north positive \[deg\].
    pub lat_deg: f64,
    /// Longitude of the origin point, east positive \[deg\].
    pub lon_deg: f64,
    /// The origin point's north coordinate in the run's frame \[m\].
    #[serde(default)]
    pub north_m: f64,
    /// The origin point's east coordinate in the run's frame \[m\].
    #[serde(default)]
    pub east_m: f64,
}

impl GeoOrigin {
    /// Checks the ranges.
    ///
    /// # Errors
    /// The first value out of range.
    pub fn validate(&self) -> Result<(), InvalidValue> {
        Range::at_least(-84.0)
            .at_most(84.0)
            .check("lat_deg", self.lat_deg)?;
        Range::at_least(-180.0)
            .at_most(180.0)
            .check("lon_deg", self.lon_deg)?;
        Range::finite().check("north_m", self.north_m)?;
        Range::finite().check("east_m", self.east_m)
    }
}

/// The mapping of one [`GeoOrigin`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalFrame {
    zone: UtmZone,
    origin: GeoOrigin,
    offset_ne: [f64; 2],
}

impl LocalFrame {
    /// The frame of `origin` (validated).
    pub fn new(origin: GeoOrigin) -> Self {
        let zone = UtmZone::containing(origin.lon_deg, origin.lat_deg);
        let p = zone.project(origin.lon_deg, origin.lat_deg);
        Self {
            zone,
            origin,
            offset_ne: [origin.north_m - p[0], origin.east_m - p[1]],
        }
    }

    /// `[north_m, east_m]` of a WGS84 position.
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> [f64; 2] {
        let p = self.zone.project(lon_deg, lat_deg);
        [p[0] + self.offset_ne[0], p[1] + self.offset_ne[1]]
    }

    /// `(lat_deg, lon_deg)` of a local position: Newton's method on [`Self::to_local`], from
    /// a spherical first guess (converges to sub-millimetre in three or four steps).
    pub fn to_geo(&self, ne: [f64; 2]) -> (f64, f64) {
        const M_PER_DEG: f64 = 111_320.0;
        let o = self.origin;
        let mut lat = o.lat_deg + (ne[0] - o.north_m) / M_PER_DEG;
        let mut lon =
            o.lon_deg + (ne[1] - o.east_m) / (M_PER_DEG * o.lat_deg.to_radians().cos().max(0.1));
        for _ in 0..8 {
            let p = self.to_local(lat, lon);
            let (en, ee) = (ne[0] - p[0], ne[1] - p[1]);
            if en.abs() < 1e-5 && ee.abs() < 1e-5 {
                break;
            }
            let h = 1e-6;
            let pl = self.to_local(lat + h, lon);
            let po = self.to_local(lat, lon + h);
            // Jacobian d[n, e] / d[lat, lon], by forward differences.
            let (a, b) = ((pl[0] - p[0]) / h, (po[0] - p[0]) / h);
            let (c, d) = ((pl[1] - p[1]) / h, (po[1] - p[1]) / h);
            let det = a * d - b * c;
            if det.abs() < 1e-9 {
                break;
            }
            lat += (d * en - b * ee) / det;
            lon += (a * ee - c * en) / det;
        }
        (lat, lon)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_and_places_the_origin() {
        let origin = GeoOrigin {
            lat_deg: 63.44,
            lon_deg: 10.40,
            north_m: 100.0,
            east_m: -50.0,
        };
        let f = LocalFrame::new(origin);
        let o = f.to_local(63.44, 10.40);
        assert!((o[0] - 100.0).abs() < 1e-9 && (o[1] + 50.0).abs() < 1e-9);
        for ne in [[0.0, 0.0], [2000.0, -3000.0], [-5000.0, 4000.0]] {
            let (lat, lon) = f.to_geo(ne);
            let back = f.to_local(lat, lon);
            assert!((back[0] - ne[0]).abs() < 1e-3 && (back[1] - ne[1]).abs() < 1e-3);
        }
        // 1 km north is about 0.009 deg of latitude.
        let (lat, _) = f.to_geo([1100.0, -50.0]);
        assert!((lat - 63.44 - 1000.0 / 111_600.0).abs() < 2e-5, "{lat}");
        assert!(GeoOrigin {
            lat_deg: 95.0,
            ..origin
        }
        .validate()
        .is_err());
    }
}
