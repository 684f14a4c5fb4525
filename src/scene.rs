//! Scene files (TOML, design.md's contract): parsing with serde, then validation that names the
//! file, the line and the key of every problem.
use crate::error::{Error, Result};
use crate::models::cook_torrance::CookTorrance;
use crate::models::oren_nayar::OrenNayar;
use crate::models::phong::Phong;
use glam::DVec3;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Largest accepted image side; 7680x4320 must work, far beyond that is a typo.
pub const MAX_IMAGE_SIDE: u32 = 16384;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Convention {
    /// Reproduces the exercise framework pixel for pixel.
    Seed,
    /// The physically sensible variant.
    Exact,
}

#[derive(Clone, Debug)]
pub struct Camera {
    pub eye: DVec3,
    pub target: DVec3,
    pub up: DVec3,
    pub focal: [f64; 2],
    pub principal: [f64; 2],
}

#[derive(Clone, Debug)]
pub struct Light {
    pub position: DVec3,
    pub color: DVec3,
    /// Phong's per-light ambient intensity; zero when absent.
    pub ambient: DVec3,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phi {
    /// The sheet read literally: cos(theta_i - theta_o).
    Polar,
    /// Oren & Nayar: cosine of the azimuth difference.
    Azimuth,
}

#[derive(Clone, Debug, PartialEq)]
pub enum Brdf {
    Lambert { albedo: DVec3 },
    CookTorrance(CookTorrance),
    OrenNayar(OrenNayar),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Shading {
    /// The Lambert renderer with the sheet's scalar MATERIAL_ALBEDO.
    Lambert { albedo: f64 },
    Phong(Phong),
    Brdf { brdfs: Vec<Brdf> },
}

#[derive(Clone, Debug)]
pub struct Material {
    pub name: String,
    pub shading: Shading,
}

#[derive(Clone, Debug)]
pub struct Object {
    pub mesh: PathBuf,
    /// Where the scene names the mesh (`scene.toml:17:8: objects[0].mesh`), for mesh errors.
    pub mesh_origin: String,
    pub material: usize,
    /// World placement: p' = translate + R_y(rotate_y) * (scale * p). Uniform scale and a
    /// rotation keep normals valid with the rotation alone.
    pub transform: Transform,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    pub translate: DVec3,
    pub scale: f64,
    pub rotate_y_deg: f64,
}

impl Transform {
    pub const IDENTITY: Transform = Transform {
        translate: DVec3::ZERO,
        scale: 1.0,
        rotate_y_deg: 0.0,
    };
    pub fn is_identity(&self) -> bool {
        *self == Transform::IDENTITY
    }
    pub fn rotate(&self, v: DVec3) -> DVec3 {
        let (s, c) = self.rotate_y_deg.to_radians().sin_cos();
        DVec3::new(c * v.x + s * v.z, v.y, -s * v.x + c * v.z)
    }
    pub fn point(&self, p: DVec3) -> DVec3 {
        self.translate + self.rotate(p * self.scale)
    }
}

#[derive(Clone, Debug)]
pub struct Scene {
    /// The file the scene came from (for messages); paths inside are already resolved.
    pub path: PathBuf,
    pub convention: Convention,
    pub width: u32,
    pub height: u32,
    pub camera: Camera,
    pub lights: Vec<Light>,
    pub objects: Vec<Object>,
    pub materials: Vec<Material>,
}

impl Scene {
    pub fn load(path: &Path) -> Result<Scene> {
        let text = crate::fsutil::read_input_text(path, MAX_SCENE_BYTES).map_err(|e| Error::io(path, e))?;
        Scene::parse(&text, path)
    }

    /// Parses scene text; `path` names the file in messages and anchors relative mesh paths.
    pub fn parse(text: &str, path: &Path) -> Result<Scene> {
        let src = Source { path, text };
        let raw: RawScene = toml::from_str(text).map_err(|e| src.toml_error(&e))?;
        raw.validate(&src)
    }
}

impl Scene {
    /// The same view at another resolution: focal lengths and principal point scale with
    /// the image (pixels may change aspect; benchmarks care about the pixel count).
    pub fn resized(&self, width: u32, height: u32) -> Scene {
        let (kx, ky) = (width as f64 / self.width as f64, height as f64 / self.height as f64);
        let mut s = self.clone();
        s.camera.focal = [self.camera.focal[0] * kx, self.camera.focal[1] * ky];
        s.camera.principal = [self.camera.principal[0] * kx, self.camera.principal[1] * ky];
        s.width = width;
        s.height = height;
        s
    }

    /// The models a scene's objects use, for labels ("lambert", "phong", "cook-torrance", ...).
    pub fn model_names(&self) -> Vec<&'static str> {
        let mut v = Vec::new();
        for o in &self.objects {
            let names: Vec<&'static str> = match &self.materials[o.material].shading {
                Shading::Lambert { .. } => vec!["lambert"],
                Shading::Phong(_) => vec!["phong"],
                Shading::Brdf { brdfs } => brdfs
                    .iter()
                    .map(|b| match b {
                        Brdf::Lambert { .. } => "lambert-brdf",
                        Brdf::CookTorrance(_) => "cook-torrance",
                        Brdf::OrenNayar(p) if p.phi == Phi::Azimuth => "oren-nayar-azimuth",
                        Brdf::OrenNayar(_) => "oren-nayar",
                    })
                    .collect(),
            };
            for n in names {
                if !v.contains(&n) {
                    v.push(n);
                }
            }
        }
        v
    }
}

/// A number that accepts TOML integers too (`roughness = 1` is what people write).
#[derive(Clone, Copy, Debug)]
struct Num(f64);

impl<'de> Deserialize<'de> for Num {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Num, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Num;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a number")
            }
            fn visit_f64<E>(self, v: f64) -> std::result::Result<Num, E> {
                Ok(Num(v))
            }
            fn visit_i64<E>(self, v: i64) -> std::result::Result<Num, E> {
                Ok(Num(v as f64))
            }
            fn visit_u64<E>(self, v: u64) -> std::result::Result<Num, E> {
                Ok(Num(v as f64))
            }
        }
        d.deserialize_any(V)
    }
}

type V3 = Spanned<[Num; 3]>;
type V2 = Spanned<[Num; 2]>;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawScene {
    convention: Option<Spanned<String>>,
    image: RawImage,
    camera: RawCamera,
    #[serde(default)]
    lights: Vec<RawLight>,
    #[serde(default)]
    objects: Vec<Spanned<RawObject>>,
    #[serde(default)]
    materials: BTreeMap<String, Spanned<RawMaterial>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawImage {
    width: Spanned<i64>,
    height: Spanned<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCamera {
    eye: V3,
    target: V3,
    up: V3,
    focal_px: Option<V2>,
    principal_px: Option<V2>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLight {
    position: V3,
    color: V3,
    ambient: Option<V3>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObject {
    mesh: Spanned<String>,
    material: Spanned<String>,
    translate: Option<V3>,
    scale: Option<Spanned<Num>>,
    rotate_y: Option<Spanned<Num>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMaterial {
    shading: Spanned<String>,
    albedo: Option<Spanned<Num>>,
    ambient: Option<V3>,
    diffuse: Option<V3>,
    specular: Option<V3>,
    shininess: Option<Spanned<Num>>,
    brdfs: Option<Vec<Spanned<RawBrdf>>>,
}

/// One `[[materials.X.brdfs]]` entry, also the `[brdf]` table of `shadelab eval`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawBrdf {
    model: Spanned<String>,
    albedo: Option<V3>,
    roughness: Option<Spanned<Num>>,
    r0: Option<Spanned<Num>>,
    denominator: Option<Spanned<Num>>,
    sigma2: Option<Spanned<Num>>,
    phi: Option<Spanned<String>>,
}

/// The text being validated, to turn byte spans into `file:line:col`.
pub(crate) struct Source<'a> {
    pub path: &'a Path,
    pub text: &'a str,
}

impl Source<'_> {
    pub fn error(&self, span: Range<usize>, message: impl Into<String>) -> Error {
        let start = span.start.min(self.text.len());
        let before = &self.text[..start];
        let line = before.matches('\n').count() + 1;
        let col = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
        Error::Scene {
            file: self.path.to_path_buf(),
            line,
            col,
            message: message.into(),
        }
    }

    pub fn toml_error(&self, e: &toml::de::Error) -> Error {
        let msg = e.message().trim().to_string();
        match e.span() {
            Some(span) => {
                // serde's type errors name no key: add the one the span sits under.
                let msg = match key_path_at(self.text, span.start) {
                    Some(key) if !msg.contains(&key) => format!("{key}: {msg}"),
                    _ => msg,
                };
                self.error(span, msg)
            }
            None => self.error(0..0, msg),
        }
    }
}

/// The dotted key of the `key = value` line holding byte `offset`, under its table header
/// (`[[lights]]` counted into `lights[i]`); None where the line is no assignment.
fn key_path_at(text: &str, offset: usize) -> Option<String> {
    let offset = offset.min(text.len());
    let line_start = text[..offset].rfind('\n').map_or(0, |i| i + 1);
    let line = text[line_start..].lines().next().unwrap_or("");
    let (key, _) = line.split_once('=')?;
    let key = key.trim().trim_matches('"');
    if key.is_empty() || key.starts_with('[') || key.starts_with('#') {
        return None;
    }
    // The last header before this line, and how often an array header appeared.
    let mut table = String::new();
    let mut counts: BTreeMap<String, usize> = BTreeMap::new();
    for l in text[..line_start].lines().map(str::trim) {
        if let Some(name) = l.strip_prefix("[[").and_then(|r| r.split_once("]]")).map(|(n, _)| n.trim().to_string()) {
            let n = counts.entry(name.clone()).or_insert(0);
            table = format!("{name}[{}]", *n);
            *n += 1;
        } else if let Some(name) = l.strip_prefix('[').and_then(|r| r.split_once(']')).map(|(n, _)| n.trim().to_string()) {
            table = name;
        }
    }
    Some(if table.is_empty() { key.to_string() } else { format!("{table}.{key}") })
}

fn v3(v: &V3) -> DVec3 {
    let a = v.get_ref();
    DVec3::new(a[0].0, a[1].0, a[2].0)
}

/// The numeric contract (README, "Numeric contract"): every accepted value keeps every
/// intermediate of every model finite at every precision. Coordinates stay within +-1e6, so
/// squared distances (< 1e13) are far inside f32's range (3.4e38) even after an object's scale;
/// colours and albedos stay within 0..=1e6, so colour x colour x the largest Beckmann D
/// (about 2.5e7 at m = 1e-4) stays inside f32 (where f16 mode keeps them).
pub const MAX_COORDINATE: f64 = 1e6;
pub const MAX_COLOR: f64 = 1e6;

fn finite3(src: &Source, key: &str, v: &V3) -> Result<DVec3> {
    let d = v3(v);
    if !d.is_finite() {
        return Err(src.error(v.span(), format!("{key}: every component must be a finite number, got {}", show3(d))));
    }
    Ok(d)
}

/// Components as a person writes them: plain, or with an exponent when very large or small.
fn show3(d: DVec3) -> String {
    format!("[{}, {}, {}]", num(d.x), num(d.y), num(d.z))
}

fn num(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn coord3(src: &Source, key: &str, v: &V3) -> Result<DVec3> {
    let d = finite3(src, key, v)?;
    if d.abs().max_element() > MAX_COORDINATE {
        return Err(src.error(v.span(), format!("{key}: components must be within +-{MAX_COORDINATE:e} (squared distances must stay finite in f32), got {}", show3(d))));
    }
    Ok(d)
}

fn color3(src: &Source, key: &str, v: &V3) -> Result<DVec3> {
    let d = finite3(src, key, v)?;
    if d.min_element() < 0.0 || d.max_element() > MAX_COLOR {
        return Err(src.error(v.span(), format!("{key}: components must be within 0..={MAX_COLOR:e} (radiance must stay finite in f32), got {}", show3(d))));
    }
    Ok(d)
}

/// A scalar checked against a range; `what` reads like "> 0" in the message.
fn scalar(src: &Source, key: &str, v: &Spanned<Num>, ok: impl Fn(f64) -> bool, what: &str) -> Result<f64> {
    let x = v.get_ref().0;
    if !x.is_finite() || !ok(x) {
        return Err(src.error(v.span(), format!("{key}: expected a finite number {what}, got {}", num(x))));
    }
    Ok(x)
}

fn require<'t, T>(src: &Source, table: &Range<usize>, key: &str, v: &'t Option<T>, what: &str) -> Result<&'t T> {
    v.as_ref()
        .ok_or_else(|| src.error(table.clone(), format!("missing key `{key}` ({what})")))
}

/// Rejects keys that parse but do not belong to the chosen shading or model.
fn forbid(src: &Source, owner: &str, present: &[(&str, Option<Range<usize>>)], allowed: &[&str]) -> Result<()> {
    for (key, span) in present {
        if let Some(span) = span {
            if !allowed.contains(key) {
                return Err(src.error(
                    span.clone(),
                    format!("key `{key}` does not belong to {owner} (its keys: {})", allowed.join(", ")),
                ));
            }
        }
    }
    Ok(())
}

impl RawScene {
    fn validate(self, src: &Source) -> Result<Scene> {
        let convention = match &self.convention {
            None => Convention::Exact,
            Some(c) => match c.get_ref().as_str() {
                "seed" => Convention::Seed,
                "exact" => Convention::Exact,
                other => {
                    return Err(src.error(
                        c.span(),
                        format!("convention: expected \"seed\" or \"exact\", got \"{other}\""),
                    ))
                }
            },
        };
        let side = |key: &str, v: &Spanned<i64>| -> Result<u32> {
            let x = *v.get_ref();
            if x < 1 || x > MAX_IMAGE_SIDE as i64 {
                return Err(src.error(v.span(), format!("image.{key}: expected 1..={MAX_IMAGE_SIDE} pixels, got {x}")));
            }
            Ok(x as u32)
        };
        let width = side("width", &self.image.width)?;
        let height = side("height", &self.image.height)?;

        let c = &self.camera;
        let eye = coord3(src, "camera.eye", &c.eye)?;
        let target = coord3(src, "camera.target", &c.target)?;
        let up = finite3(src, "camera.up", &c.up)?;
        let f = target - eye;
        if f.length() < 1e-12 {
            return Err(src.error(c.target.span(), "camera.target: must differ from camera.eye"));
        }
        if f.normalize().cross(up).length() < 1e-9 {
            return Err(src.error(c.up.span(), "camera.up: must not be zero or parallel to the view direction"));
        }
        let pair = |key: &str, v: &Option<V2>, default: [f64; 2], positive: bool| -> Result<[f64; 2]> {
            let Some(v) = v else { return Ok(default) };
            let a = [v.get_ref()[0].0, v.get_ref()[1].0];
            if a.iter().any(|x| !x.is_finite() || (positive && *x <= 0.0) || x.abs() > 1e7) {
                let what = if positive { "finite numbers in (0, 1e7]" } else { "finite numbers within +-1e7" };
                return Err(src.error(v.span(), format!("camera.{key}: expected {what}, got {a:?}")));
            }
            Ok(a)
        };
        let camera = Camera {
            eye,
            target,
            up,
            focal: pair("focal_px", &c.focal_px, [width as f64, height as f64], true)?,
            principal: pair("principal_px", &c.principal_px, [width as f64 / 2.0, height as f64 / 2.0], false)?,
        };

        let mut lights = Vec::new();
        for (i, l) in self.lights.iter().enumerate() {
            lights.push(Light {
                position: coord3(src, &format!("lights[{i}].position"), &l.position)?,
                color: color3(src, &format!("lights[{i}].color"), &l.color)?,
                ambient: match &l.ambient {
                    Some(a) => color3(src, &format!("lights[{i}].ambient"), a)?,
                    None => DVec3::ZERO,
                },
            });
        }

        let mut materials = Vec::new();
        let mut index = BTreeMap::new();
        for (name, m) in &self.materials {
            index.insert(name.clone(), materials.len());
            materials.push(Material {
                name: name.clone(),
                shading: m.get_ref().validate(src, name, m.span())?,
            });
        }

        if self.objects.is_empty() {
            return Err(src.error(0..0, "the scene has no [[objects]]: nothing to render"));
        }
        let dir = src.path.parent().unwrap_or(Path::new("."));
        let mut objects = Vec::new();
        for (i, o) in self.objects.iter().enumerate() {
            let o = o.get_ref();
            let material = *index.get(o.material.get_ref()).ok_or_else(|| {
                let known: Vec<_> = index.keys().map(String::as_str).collect();
                src.error(
                    o.material.span(),
                    format!(
                        "objects[{i}].material: no material \"{}\" (defined: {})",
                        o.material.get_ref(),
                        if known.is_empty() { "none".to_string() } else { known.join(", ") }
                    ),
                )
            })?;
            let transform = Transform {
                translate: match &o.translate {
                    Some(t) => coord3(src, &format!("objects[{i}].translate"), t)?,
                    None => DVec3::ZERO,
                },
                scale: match &o.scale {
                    Some(s) => scalar(src, &format!("objects[{i}].scale"), s, |x| (1e-6..=1e6).contains(&x), "in 1e-6..=1e6 (positions must stay finite in f32)")?,
                    None => 1.0,
                },
                rotate_y_deg: match &o.rotate_y {
                    Some(r) => scalar(src, &format!("objects[{i}].rotate_y"), r, |_| true, "(degrees)")?,
                    None => 0.0,
                },
            };
            let origin = match src.error(o.mesh.span(), String::new()) {
                Error::Scene { line, col, .. } => format!("{}:{line}:{col}: objects[{i}].mesh", src.path.display()),
                _ => format!("objects[{i}].mesh"),
            };
            objects.push(Object {
                mesh: dir.join(o.mesh.get_ref()),
                mesh_origin: origin,
                material,
                transform,
            });
        }
        Ok(Scene {
            path: src.path.to_path_buf(),
            convention,
            width,
            height,
            camera,
            lights,
            objects,
            materials,
        })
    }
}

impl RawMaterial {
    fn validate(&self, src: &Source, name: &str, span: Range<usize>) -> Result<Shading> {
        let key = |k: &str| format!("materials.{name}.{k}");
        let present = [
            ("albedo", self.albedo.as_ref().map(|v| v.span())),
            ("ambient", self.ambient.as_ref().map(|v| v.span())),
            ("diffuse", self.diffuse.as_ref().map(|v| v.span())),
            ("specular", self.specular.as_ref().map(|v| v.span())),
            ("shininess", self.shininess.as_ref().map(|v| v.span())),
            ("brdfs", self.brdfs.as_ref().and_then(|b| b.first()).map(|v| v.span())),
        ];
        let shading = self.shading.get_ref().as_str();
        let owner = format!("shading = \"{shading}\" (materials.{name})");
        match shading {
            "lambert" => {
                forbid(src, &owner, &present, &["albedo"])?;
                let a = require(src, &span, &key("albedo"), &self.albedo, "a number, the sheet's MATERIAL_ALBEDO")?;
                Ok(Shading::Lambert {
                    albedo: scalar(src, &key("albedo"), a, |x| (0.0..=MAX_COLOR).contains(&x), "in 0..=1e6 (radiance must stay finite in f32)")?,
                })
            }
            "phong" => {
                forbid(src, &owner, &present, &["ambient", "diffuse", "specular", "shininess"])?;
                let rgb = |k: &str, v: &Option<V3>| -> Result<DVec3> {
                    color3(src, &key(k), require(src, &span, &key(k), v, "[r, g, b]")?)
                };
                let m = require(src, &span, &key("shininess"), &self.shininess, "a number >= 0")?;
                Ok(Shading::Phong(Phong {
                    ambient: rgb("ambient", &self.ambient)?,
                    diffuse: rgb("diffuse", &self.diffuse)?,
                    specular: rgb("specular", &self.specular)?,
                    shininess: scalar(src, &key("shininess"), m, |x| x == 0.0 || (1e-3..=1e4).contains(&x), "0 or in 1e-3..=1e4 (f16 overflows at 65504; smaller values round to 0 in f16 and f32 exponents)")?,
                }))
            }
            "brdf" => {
                forbid(src, &owner, &present, &["brdfs"])?;
                let list = self.brdfs.as_deref().unwrap_or_default();
                if list.is_empty() {
                    return Err(src.error(span, format!("materials.{name}: shading = \"brdf\" needs at least one [[materials.{name}.brdfs]] entry")));
                }
                let brdfs = list
                    .iter()
                    .enumerate()
                    .map(|(i, b)| b.get_ref().validate(src, &key(&format!("brdfs[{i}]")), b.span()))
                    .collect::<Result<_>>()?;
                Ok(Shading::Brdf { brdfs })
            }
            other => Err(src.error(
                self.shading.span(),
                format!("{}: unknown shading \"{other}\" (expected \"lambert\", \"phong\" or \"brdf\")", key("shading")),
            )),
        }
    }
}

impl RawBrdf {
    pub(crate) fn validate(&self, src: &Source, prefix: &str, span: Range<usize>) -> Result<Brdf> {
        let key = |k: &str| format!("{prefix}.{k}");
        let present = [
            ("albedo", self.albedo.as_ref().map(|v| v.span())),
            ("roughness", self.roughness.as_ref().map(|v| v.span())),
            ("r0", self.r0.as_ref().map(|v| v.span())),
            ("denominator", self.denominator.as_ref().map(|v| v.span())),
            ("sigma2", self.sigma2.as_ref().map(|v| v.span())),
            ("phi", self.phi.as_ref().map(|v| v.span())),
        ];
        let model = self.model.get_ref().as_str();
        let owner = format!("model = \"{model}\" ({prefix})");
        let albedo = || -> Result<DVec3> {
            color3(src, &key("albedo"), require(src, &span, &key("albedo"), &self.albedo, "[r, g, b]")?)
        };
        match model {
            "lambert" => {
                forbid(src, &owner, &present, &["albedo"])?;
                Ok(Brdf::Lambert { albedo: albedo()? })
            }
            "cook-torrance" => {
                forbid(src, &owner, &present, &["albedo", "roughness", "r0", "denominator"])?;
                let m = require(src, &span, &key("roughness"), &self.roughness, "the Beckmann m, a number > 0")?;
                let r0 = require(src, &span, &key("r0"), &self.r0, "Fresnel reflectance at normal incidence, 0..1")?;
                let denominator = match &self.denominator {
                    Some(d) => scalar(src, &key("denominator"), d, |x| (1e-3..=1e3).contains(&x), "in 1e-3..=1e3 (the sheet's 4, the framework's 1)")?,
                    None => 4.0,
                };
                Ok(Brdf::CookTorrance(CookTorrance {
                    albedo: albedo()?,
                    m: scalar(src, &key("roughness"), m, |x| (1e-4..=100.0).contains(&x), "in 1e-4..=100 (the Beckmann m; 1/(4 m^2) must stay finite in f32)")?,
                    r0: scalar(src, &key("r0"), r0, |x| (0.0..=1.0).contains(&x), "in 0..=1")?,
                    denominator,
                }))
            }
            "oren-nayar" => {
                forbid(src, &owner, &present, &["albedo", "sigma2", "phi"])?;
                let s2 = require(src, &span, &key("sigma2"), &self.sigma2, "the sheet's sigma^2, a number >= 0")?;
                let phi = match &self.phi {
                    None => Phi::Polar,
                    Some(p) => match p.get_ref().as_str() {
                        "polar" => Phi::Polar,
                        "azimuth" => Phi::Azimuth,
                        other => {
                            return Err(src.error(
                                p.span(),
                                format!("{}: expected \"polar\" or \"azimuth\", got \"{other}\"", key("phi")),
                            ))
                        }
                    },
                };
                Ok(Brdf::OrenNayar(OrenNayar {
                    albedo: albedo()?,
                    sigma2: scalar(src, &key("sigma2"), s2, |x| (0.0..=1e4).contains(&x), "in 0..=1e4 (f16 carries it: its range ends at 65504)")?,
                    phi,
                }))
            }
            other => Err(src.error(
                self.model.span(),
                format!(
                    "{}: unknown model \"{other}\" (expected \"lambert\", \"cook-torrance\" or \"oren-nayar\")",
                    key("model")
                ),
            )),
        }
    }
}

/// The file of `shadelab eval`: one `[brdf]` table with the keys of a brdfs entry.
/// The largest scene or BRDF file read (16 MiB: a scene of 100,000 lights is about 10 MB).
pub const MAX_SCENE_BYTES: u64 = 16 << 20;

pub fn load_brdf(path: &Path) -> Result<Brdf> {
    let text = crate::fsutil::read_input_text(path, MAX_SCENE_BYTES).map_err(|e| Error::io(path, e))?;
    parse_brdf(&text, path)
}

/// Parses a BRDF file's text (`path` names it in messages).
pub fn parse_brdf(text: &str, path: &Path) -> Result<Brdf> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct RawBrdfFile {
        brdf: Spanned<RawBrdf>,
    }
    let src = Source { path, text };
    let raw: RawBrdfFile = toml::from_str(text).map_err(|e| src.toml_error(&e))?;
    raw.brdf.get_ref().validate(&src, "brdf", raw.brdf.span())
}
