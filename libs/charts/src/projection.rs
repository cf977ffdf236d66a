//! WGS84 longitude/latitude to UTM, in pure Rust (no PROJ).
//!
//! Transverse Mercator by Krüger's series in the third flattening n to order n^4 (Karney 2011,
//! "Transverse Mercator with an accuracy of a few nanometers"; the 4th-order truncation is good
//! to well under a millimetre within a zone and stays at centimetres a few zones out, which is
//! what a chart that straddles a zone edge needs). WGS84 and GRS80 (ETRS89) differ by 0.1 mm in
//! the semi-minor axis, so one ellipsoid serves both.

use std::fmt;

const A_M: f64 = 6_378_137.0;
const F: f64 = 1.0 / 298.257_223_563;
const K0: f64 = 0.9996;
const FALSE_EASTING_M: f64 = 500_000.0;
const FALSE_NORTHING_SOUTH_M: f64 = 10_000_000.0;

/// A UTM zone: number 1..=60 and hemisphere.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct UtmZone {
    /// Zone number, 1..=60 (central meridian `6 * zone - 183` degrees).
    pub zone: u8,
    /// Northern hemisphere (false northing 0) or southern (false northing 10 000 km).
    pub north: bool,
}

impl UtmZone {
    /// The zone whose 6-degree band holds `lon_deg` (no Norway/Svalbard exceptions: a chart is
    /// one plane, and Kartverket itself publishes all of Norway in zone 33).
    pub fn containing(lon_deg: f64, lat_deg: f64) -> UtmZone {
        let lon = (lon_deg + 180.0).rem_euclid(360.0);
        let zone = ((lon / 6.0).floor() as i64 + 1).clamp(1, 60) as u8;
        UtmZone {
            zone,
            north: lat_deg >= 0.0,
        }
    }

    /// Central meridian \[deg\].
    pub fn central_meridian_deg(&self) -> f64 {
        6.0 * f64::from(self.zone) - 183.0
    }

    /// The EPSG code of WGS84 / UTM in this zone (326zz north, 327zz south).
    pub fn epsg(&self) -> u32 {
        (if self.north { 32600 } else { 32700 }) + u32::from(self.zone)
    }

    /// Projects WGS84 `lon_deg, lat_deg` to `[northing_m, easting_m]` in this zone.
    pub fn project(&self, lon_deg: f64, lat_deg: f64) -> [f64; 2] {
        let n = F / (2.0 - F);
        let n2 = n * n;
        let n3 = n2 * n;
        let n4 = n3 * n;
        let a_rect = A_M / (1.0 + n) * (1.0 + n2 / 4.0 + n4 / 64.0);
        let alpha = [
            n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0 + 41.0 * n4 / 180.0,
            13.0 * n2 / 48.0 - 3.0 * n3 / 5.0 + 557.0 * n4 / 1440.0,
            61.0 * n3 / 240.0 - 103.0 * n4 / 140.0,
            49561.0 * n4 / 161_280.0,
        ];
        let phi = lat_deg.to_radians();
        let lambda = (lon_deg - self.central_meridian_deg()).to_radians();
        let c = 2.0 * n.sqrt() / (1.0 + n);
        let sin_phi = phi.sin();
        // conformal latitude, as tau = tan(chi)
        let t = (sin_phi.atanh() - c * (c * sin_phi).atanh()).sinh();
        let xi_p = t.atan2(lambda.cos());
        let eta_p = (lambda.sin() / (1.0 + t * t).sqrt()).atanh();
        let mut xi = xi_p;
        let mut eta = eta_p;
        for (j, a) in alpha.iter().enumerate() {
            let k = 2.0 * (j as f64 + 1.0);
            xi += a * (k * xi_p).sin() * (k * eta_p).cosh();
            eta += a * (k * xi_p).cos() * (k * eta_p).sinh();
        }
        let easting_m = FALSE_EASTING_M + K0 * a_rect * eta;
        let northing_m = K0 * a_rect * xi
            + if self.north {
                0.0
            } else {
                FALSE_NORTHING_SOUTH_M
            };
        [northing_m, easting_m]
    }
}

impl fmt::Display for UtmZone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "UTM {}{}", self.zone, if self.north { 'N' } else { 'S' })
    }
}

/// The plane a chart's NED coordinates are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ChartFrame {
    /// UTM: x = North = northing, y = East = easting, metres (EPSG 326zz/327zz, or ETRS89 258zz,
    /// which agree to centimetres).
    Utm(UtmZone),
    /// A local metric plane with an arbitrary origin (x = North, y = East, metres), as declared
    /// by a GeoJSON chart.
    Local,
}

impl fmt::Display for ChartFrame {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ChartFrame::Utm(z) => write!(f, "{z}"),
            ChartFrame::Local => write!(f, "local"),
        }
    }
}

/// The coordinate system a source declares, before projection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum SourceCrs {
    /// Longitude, latitude in degrees (WGS84 or ETRS89).
    Geographic,
    /// Metric easting, northing in a UTM zone.
    Utm(UtmZone),
    /// Metric easting, northing in a local plane.
    Local,
}

impl SourceCrs {
    /// From an EPSG code, if it is one this crate knows how to place.
    pub(crate) fn from_epsg(code: u32) -> Option<SourceCrs> {
        match code {
            4326 | 4258 | 4230 => Some(SourceCrs::Geographic),
            32601..=32660 => Some(SourceCrs::Utm(UtmZone {
                zone: (code - 32600) as u8,
                north: true,
            })),
            32701..=32760 => Some(SourceCrs::Utm(UtmZone {
                zone: (code - 32700) as u8,
                north: false,
            })),
            // ETRS89 / UTM zones 28N..38N (Kartverket uses 25832, 25833, 25835)
            25828..=25838 => Some(SourceCrs::Utm(UtmZone {
                zone: (code - 25800) as u8,
                north: true,
            })),
            _ => None,
        }
    }

    /// From a CRS name as GeoJSON (2008) and OGC URNs spell it: `EPSG:25833`,
    /// `urn:ogc:def:crs:EPSG::25833`, `urn:ogc:def:crs:OGC:1.3:CRS84`, or `local`.
    pub(crate) fn from_name(name: &str) -> Option<SourceCrs> {
        let lower = name.trim().to_ascii_lowercase();
        if lower == "local" || lower == "fairway:local" {
            return Some(SourceCrs::Local);
        }
        if lower.ends_with("crs84") || lower.ends_with("crs:84") {
            return Some(SourceCrs::Geographic);
        }
        if lower.contains("epsg") {
            let digits: String = lower
                .rsplit(|c: char| !c.is_ascii_digit())
                .find(|s| !s.is_empty())?
                .to_string();
            return SourceCrs::from_epsg(digits.parse().ok()?);
        }
        None
    }

    /// From an ESRI/OGC WKT string such as a shapefile's `.prj`.
    pub(crate) fn from_wkt(wkt: &str) -> Option<SourceCrs> {
        let t = wkt.trim();
        let upper = t.to_ascii_uppercase();
        if upper.starts_with("GEOGCS") || upper.starts_with("GEOGCRS") {
            return Some(SourceCrs::Geographic);
        }
        // "ETRS_1989_UTM_Zone_33N", "WGS 84 / UTM zone 32N", "UTM Zone 10, Northern Hemisphere"
        let idx = upper.find("UTM")?;
        let rest = &upper[idx + 3..];
        let rest = rest.trim_start_matches(|c: char| !c.is_ascii_digit());
        let digits: String = rest.chars().take_while(|c| c.is_ascii_digit()).collect();
        let zone: u8 = digits.parse().ok()?;
        if !(1..=60).contains(&zone) {
            return None;
        }
        let after = rest[digits.len()..].trim_start_matches([' ', '_']);
        let north = !(after.starts_with('S') || upper.contains("SOUTHERN"));
        Some(SourceCrs::Utm(UtmZone { zone, north }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // References from GDAL 3.6 / PROJ (gdaltransform -s_srs EPSG:4326 -t_srs EPSG:zzzzz).
    #[test]
    fn matches_proj_to_a_millimetre() {
        let cases = [
            // (lon, lat, zone, north, easting, northing)
            (6.15, 62.47, 33, true, 44_661.006_969_6, 6_957_813.539_539_6), // Ålesund, zone 33
            (-122.45, 47.28, 10, true, 541_595.069_315, 5_236_426.933_535), // Tacoma
            (61.0, -32.5, 41, false, 312_105.408_803, 6_402_378.439_470),   // S-64 cells
            (9.0, 70.0, 33, true, 271_293.256_171, 7_777_138.716_834),
        ];
        for (lon, lat, zone, north, e, n) in cases {
            let p = UtmZone { zone, north }.project(lon, lat);
            assert!((p[0] - n).abs() < 2e-3, "{lon} {lat}: N {} vs {n}", p[0]);
            assert!((p[1] - e).abs() < 2e-3, "{lon} {lat}: E {} vs {e}", p[1]);
        }
    }

    #[test]
    fn zone_choice_and_names() {
        assert_eq!(
            UtmZone::containing(-122.45, 47.28),
            UtmZone {
                zone: 10,
                north: true
            }
        );
        assert_eq!(UtmZone::containing(61.0, -32.5).epsg(), 32741);
        assert_eq!(UtmZone::containing(180.0, 0.0).zone, 1);
        assert_eq!(
            SourceCrs::from_name("urn:ogc:def:crs:EPSG::25833"),
            Some(SourceCrs::Utm(UtmZone {
                zone: 33,
                north: true
            }))
        );
        assert_eq!(
            SourceCrs::from_name("urn:ogc:def:crs:OGC:1.3:CRS84"),
            Some(SourceCrs::Geographic)
        );
        assert_eq!(SourceCrs::from_name("EPSG:32741").unwrap(), {
            SourceCrs::Utm(UtmZone {
                zone: 41,
                north: false,
            })
        });
        assert_eq!(SourceCrs::from_name("EPSG:3857"), None);
        let prj = r#"PROJCS["ETRS_1989_UTM_Zone_33N",GEOGCS["GCS_ETRS_1989"]]"#;
        assert_eq!(
            SourceCrs::from_wkt(prj),
            Some(SourceCrs::Utm(UtmZone {
                zone: 33,
                north: true
            }))
        );
        assert_eq!(
            SourceCrs::from_wkt(r#"GEOGCS["GCS_WGS_1984"]"#),
            Some(SourceCrs::Geographic)
        );
    }
}
