//! Where the marker labels of a 2D plot go: a greedy placement on rectangles, no
//! egui and no GPU, so that its rules are tested without fonts.
//!
//! A label had gone above and right of its marker, or to the first other corner
//! free of the labels already placed, whatever the frame: near the right edge it
//! was clipped by the plot's clip rect (the 3-DOF u locus printed "η = (" at
//! Re k ≈ 0.66), and two markers at one place put their labels in two corners
//! that both ran out of the plot. Now every candidate place is tried in order,
//! also shifted inside the frame, and the first that is inside the frame and
//! covers no text, no marker and no curve, and stands nearer its own marker than
//! any like it, wins ([`place_labels`]); markers drawn on top of each other share
//! one label ([`merge_coincident`]).

/// `[x0, y0, x1, y1]` in screen points, y down (as [`crate::render::layout`]).
pub type Rect = [f32; 4];
/// A straight piece of a curve on screen.
pub type Segment = [[f32; 2]; 2];

/// Gap between a marker's edge and its label's text (points).
pub const GAP: f32 = 3.0;
/// Room kept free around a placed label: with 1 point, two labels side by side
/// read as one ("η = 0.1089t = 30.37 s" on the small 3-DOF u caption locus).
const PAD: f32 = 4.0;
/// How far inside its rectangle a curve starts to count as crossing a label: the
/// rectangle is the text's line box, the glyphs leave about this much free.
const INK_INSET: [f32; 2] = [1.0, 2.0];

/// A marker as an obstacle: its bounding square and its look (markers of one look
/// — shape, fill, colour — are one kind, e.g. the turning points).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mark {
    pub rect: Rect,
    pub look: usize,
}

/// A marker's label before its text is measured.
#[derive(Clone, Debug, PartialEq)]
pub struct MarkerLabel {
    /// The marker's centre.
    pub anchor: [f32; 2],
    /// Half the marker's size: the label keeps [`GAP`] from this.
    pub radius: f32,
    /// The marker's [`Mark::look`].
    pub look: usize,
    pub text: String,
}

/// A label to place: where its marker is and how big its text is.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LabelBox {
    pub anchor: [f32; 2],
    pub radius: f32,
    pub look: usize,
    /// Width and height of the text.
    pub size: [f32; 2],
}

/// What is on the plot already, for [`place_labels`].
#[derive(Clone, Copy, Debug, Default)]
pub struct Scene<'a> {
    /// The plot area: labels stay inside it.
    pub frame: Rect,
    /// Text already there (a legend over the data, annotations).
    pub text: &'a [Rect],
    /// Every marker, labelled or not.
    pub marks: &'a [Mark],
    /// The data curves.
    pub curves: &'a [Segment],
}

/// One label for markers that are drawn over each other (their centres closer
/// than the sum of their half sizes) and whose labels name the same quantity
/// ("η = 0.101" and "η = 0.107" → "η = 0.101, 0.107"): two such labels could
/// only stand side by side or stacked, each as near the other marker as its own,
/// so which value belongs to which marker could not be read anyway. Labels with
/// different names ("t = 16.4 s" and "η = 0.1") stay apart and are placed one by
/// one; the same text twice is printed once.
///
/// The merged label's anchor is the mean of its markers', its radius reaches
/// over all of them, its look is its first marker's; the order is the input
/// order (by first member).
pub fn merge_coincident(labels: &[MarkerLabel]) -> Vec<MarkerLabel> {
    // (members, name) per group
    let mut groups: Vec<(Vec<usize>, Option<&str>)> = Vec::new();
    for (i, l) in labels.iter().enumerate() {
        let name = name_of(&l.text);
        let joins = groups.iter_mut().find(|(members, gname)| {
            let same = match (name, *gname) {
                (Some(a), Some(b)) => a == b,
                _ => members.iter().all(|&j| labels[j].text == l.text),
            };
            same && members.iter().any(|&j| {
                let m = &labels[j];
                dist(m.anchor, l.anchor) < m.radius + l.radius
            })
        });
        match joins {
            Some((members, _)) => members.push(i),
            None => groups.push((vec![i], name)),
        }
    }
    groups
        .into_iter()
        .map(|(members, name)| {
            let n = members.len() as f32;
            let anchor =
                [0, 1].map(|c| members.iter().map(|&j| labels[j].anchor[c]).sum::<f32>() / n);
            let radius = members
                .iter()
                .map(|&j| dist(anchor, labels[j].anchor) + labels[j].radius)
                .fold(0.0, f32::max);
            let mut values: Vec<&str> = Vec::new();
            for &j in &members {
                let t = labels[j].text.as_str();
                let v = name.map_or(t, |nm| &t[nm.len() + 3..]);
                if !values.contains(&v) {
                    values.push(v);
                }
            }
            let text = match name {
                Some(nm) => format!("{nm} = {}", values.join(", ")),
                None => values.join(", "),
            };
            MarkerLabel {
                anchor,
                radius,
                look: labels[members[0]].look,
                text,
            }
        })
        .collect()
}

/// The name of a label "name = value" (`None` without " = ").
fn name_of(text: &str) -> Option<&str> {
    text.find(" = ").map(|i| &text[..i])
}

/// Points closer than this (screen points) to the last kept one are left out of
/// [`curve_segments`]: the curve moves by less than that, well inside a line's
/// width, and a slow root's 2001 samples become a few hundred segments.
pub const CURVE_STEP: f32 = 0.5;

/// A curve's screen points as the segments [`place_labels`] avoids: a point within
/// [`CURVE_STEP`] of the last kept one is skipped (the end of a run is kept), a
/// non-finite point breaks the curve. On the 3-DOF u locus the labels had tested
/// 8097 segments, most of them under a point long where the slow roots crawl, and
/// the placement cost the explorer 1.7–3.4 ms a frame.
pub fn curve_segments(points: impl IntoIterator<Item = [f32; 2]>, out: &mut Vec<Segment>) {
    let mut kept: Option<[f32; 2]> = None;
    let mut skipped: Option<[f32; 2]> = None;
    for p in points {
        if !(p[0].is_finite() && p[1].is_finite()) {
            if let (Some(k), Some(q)) = (kept, skipped) {
                out.push([k, q]);
            }
            (kept, skipped) = (None, None);
            continue;
        }
        match kept {
            Some(k) if dist(k, p) < CURVE_STEP => skipped = Some(p),
            Some(k) => {
                out.push([k, p]);
                (kept, skipped) = (Some(p), None);
            }
            None => kept = Some(p),
        }
    }
    if let (Some(k), Some(q)) = (kept, skipped) {
        out.push([k, q]);
    }
}

/// The rectangle of each label's text, in input order (the first placed get the
/// places they like best: give the most important first).
///
/// The candidates around the marker, in order: above right (where labels have
/// always gone), above left, below right, below left, right, left, above, below,
/// then twice and three times as far out on the diagonals; then each of these
/// shifted inside the frame. The first candidate that
/// - lies inside the frame,
/// - overlaps neither a label placed before nor the scene's text,
/// - covers no marker,
/// - has its middle nearer its own marker than any other marker of the same look,
/// - and is crossed by no curve
///
/// wins; where none is that good the one that is least bad, in that order of
/// badness (by area outside the frame, over text, over markers, by the number of
/// markers like its own that are nearer, by its ring, by the length of curve
/// across it). A label is never clipped by the frame unless it is larger than the
/// frame.
///
/// (Without the rule of the nearest marker a label flipped left at the right edge
/// of the 3-DOF u caption locus stood right above the neighbouring turning point,
/// whose value it is not; without the curves the labels that rule moved stood on
/// the loop of a branch of the 3-DOF θ locus, unreadable. A curve across a label
/// is the lesser evil: put before the rings, it sent a transition point's label
/// three steps out, nearer the next transition point than its own.)
pub fn place_labels(scene: &Scene, labels: &[LabelBox]) -> Vec<Rect> {
    let mut placed: Vec<Rect> = Vec::with_capacity(labels.len());
    for l in labels {
        let raw = candidates(l);
        let shifted = raw
            .iter()
            .map(|(r, ring)| (shift_inside(*r, scene.frame), *ring))
            .filter(|c| !raw.contains(c));
        let all: Vec<(Rect, u8)> = raw.iter().copied().chain(shifted).collect();
        // the curves near any of the candidates
        let reach = all.iter().map(|c| c.0).fold(all[0].0, |u, r| {
            [
                u[0].min(r[0]),
                u[1].min(r[1]),
                u[2].max(r[2]),
                u[3].max(r[3]),
            ]
        });
        let curves: Vec<Segment> = scene
            .curves
            .iter()
            .filter(|s| may_cross(**s, reach) && length_inside(**s, reach) > 0.0)
            .copied()
            .collect();
        let cost = |(r, ring): &(Rect, u8)| {
            let text: f32 = placed
                .iter()
                .chain(scene.text)
                .map(|q| overlap(*r, pad(*q)))
                .sum();
            let over_marks: f32 = scene.marks.iter().map(|m| overlap(*r, m.rect)).sum();
            let ink = [
                r[0] + INK_INSET[0],
                r[1] + INK_INSET[1],
                r[2] - INK_INSET[0],
                r[3] - INK_INSET[1],
            ];
            let crossed: f32 = curves.iter().map(|s| length_inside(*s, ink)).sum();
            let nearer = nearer_like(l, *r, scene.marks);
            let outside = area(*r) - overlap(*r, scene.frame);
            (outside, text, over_marks, nearer, *ring, crossed)
        };
        let mut best = (all[0].0, cost(&all[0]));
        for c in &all[1..] {
            if best.1 == (0.0, 0.0, 0.0, 0, 0, 0.0) {
                break;
            }
            let k = cost(c);
            if k < best.1 {
                best = (c.0, k);
            }
        }
        placed.push(best.0);
    }
    placed
}

/// How many markers of the label's look are nearer the middle of its text `r`
/// than its own (by the middle: a label's end may reach over the next marker, it
/// is read as of the marker beside its start; the label's own markers lie within
/// its radius).
fn nearer_like(l: &LabelBox, r: Rect, marks: &[Mark]) -> usize {
    let mid = centre(r);
    let own = dist(l.anchor, mid);
    marks
        .iter()
        .filter(|m| m.look == l.look)
        .map(|m| centre(m.rect))
        .filter(|c| dist(*c, l.anchor) > l.radius && dist(*c, mid) < own)
        .count()
}

/// A thin line from a label's marker to its text where the label stands further
/// out than the places next to the marker (twice the gap of a place beside it),
/// or nearer another marker like its own: in a small, crowded panel labels went
/// two or three steps out, free of markers but next to other ones, or had no
/// place but one between two turning points. From the marker's edge to the
/// nearest point of the text's rectangle; `None` for a label next to its marker
/// alone.
pub fn leader(l: &LabelBox, r: Rect, marks: &[Mark]) -> Option<Segment> {
    let [x, y] = l.anchor;
    let q = [x.clamp(r[0], r[2]), y.clamp(r[1], r[3])];
    let d = dist(l.anchor, q);
    let far = d > 2.0 * (l.radius + GAP);
    // (a line shorter than a gap would not show)
    if !(far || d > l.radius + 2.0 + GAP && nearer_like(l, r, marks) > 0) {
        return None;
    }
    let u = [(q[0] - x) / d, (q[1] - y) / d];
    let from = l.radius + 1.0;
    let to = d - 1.0;
    Some([
        [x + u[0] * from, y + u[1] * from],
        [x + u[0] * to, y + u[1] * to],
    ])
}

/// The candidate rectangles around a label's marker, in order of preference, each
/// with its ring (0 next to the marker, 1 and 2 further out).
fn candidates(l: &LabelBox) -> Vec<(Rect, u8)> {
    let [x, y] = l.anchor;
    let [w, h] = l.size;
    let off = l.radius + GAP;
    let mut mins = Vec::with_capacity(14);
    for (ring, k) in [(0u8, 1.0), (1, 2.0), (2, 3.0)] {
        let d = off * k;
        // (k > 1: further out on the diagonals, a step of a text height up or down)
        let up = d + h * (k - 1.0);
        mins.extend(
            [
                [x + d, y - up - h],
                [x - d - w, y - up - h],
                [x + d, y + up],
                [x - d - w, y + up],
            ]
            .map(|m| (m, ring)),
        );
        if ring == 0 {
            mins.extend(
                [
                    [x + off, y - 0.5 * h],
                    [x - off - w, y - 0.5 * h],
                    [x - 0.5 * w, y - off - h],
                    [x - 0.5 * w, y + off],
                ]
                .map(|m| (m, ring)),
            );
        }
    }
    mins.into_iter()
        .map(|([x0, y0], ring)| ([x0, y0, x0 + w, y0 + h], ring))
        .collect()
}

/// `r` moved the least to lie inside `frame` (to its left/top edge where it is
/// wider/taller than the frame).
fn shift_inside(r: Rect, frame: Rect) -> Rect {
    // along one axis: [lo, hi] into [flo, fhi]
    let shift = |lo: f32, hi: f32, flo: f32, fhi: f32| {
        if lo < flo || hi - lo > fhi - flo {
            flo - lo
        } else if hi > fhi {
            fhi - hi
        } else {
            0.0
        }
    };
    let dx = shift(r[0], r[2], frame[0], frame[2]);
    let dy = shift(r[1], r[3], frame[1], frame[3]);
    [r[0] + dx, r[1] + dy, r[2] + dx, r[3] + dy]
}

fn pad(r: Rect) -> Rect {
    [r[0] - PAD, r[1] - PAD, r[2] + PAD, r[3] + PAD]
}

fn area(r: Rect) -> f32 {
    (r[2] - r[0]).max(0.0) * (r[3] - r[1]).max(0.0)
}

/// Area of the intersection of two rectangles (0 where they only touch).
pub fn overlap(a: Rect, b: Rect) -> f32 {
    area([
        a[0].max(b[0]),
        a[1].max(b[1]),
        a[2].min(b[2]),
        a[3].min(b[3]),
    ])
}

/// Whether `s`'s bounding box meets `r` (edges included): where it does not,
/// [`length_inside`] is 0, so the test sorts out the segments far from a label
/// with four comparisons before the clipping's divisions (each label looks at every
/// segment of the plot once).
fn may_cross(s: Segment, r: Rect) -> bool {
    let [a, b] = s;
    a[0].max(b[0]) >= r[0]
        && a[0].min(b[0]) <= r[2]
        && a[1].max(b[1]) >= r[1]
        && a[1].min(b[1]) <= r[3]
}

/// Length of the part of `s` inside `r` (Liang–Barsky clipping).
fn length_inside(s: Segment, r: Rect) -> f32 {
    let [a, b] = s;
    if !(a.iter().chain(&b).all(|v| v.is_finite())) {
        return 0.0;
    }
    let d = [b[0] - a[0], b[1] - a[1]];
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for (p, q) in [
        (-d[0], a[0] - r[0]),
        (d[0], r[2] - a[0]),
        (-d[1], a[1] - r[1]),
        (d[1], r[3] - a[1]),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return 0.0;
            }
        } else if p < 0.0 {
            t0 = t0.max(q / p);
        } else {
            t1 = t1.min(q / p);
        }
    }
    if t1 > t0 {
        (t1 - t0) * d[0].hypot(d[1])
    } else {
        0.0
    }
}

fn centre(r: Rect) -> [f32; 2] {
    [0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3])]
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

#[cfg(test)]
mod tests {
    use super::*;

    const FRAME: Rect = [0.0, 0.0, 400.0, 300.0];
    const SIZE: [f32; 2] = [60.0, 14.0];

    /// Distance from `p` to the rectangle `r` (0 inside).
    fn dist_to(p: [f32; 2], r: Rect) -> f32 {
        let dx = (r[0] - p[0]).max(p[0] - r[2]).max(0.0);
        let dy = (r[1] - p[1]).max(p[1] - r[3]).max(0.0);
        dx.hypot(dy)
    }

    fn boxed(anchor: [f32; 2]) -> LabelBox {
        LabelBox {
            anchor,
            radius: 5.5,
            look: 0,
            size: SIZE,
        }
    }

    fn free(frame: Rect) -> Scene<'static> {
        Scene {
            frame,
            ..Default::default()
        }
    }

    fn mark(c: [f32; 2], look: usize) -> Mark {
        Mark {
            rect: [c[0] - 5.5, c[1] - 5.5, c[0] + 5.5, c[1] + 5.5],
            look,
        }
    }

    fn inside(r: Rect, frame: Rect) -> bool {
        r[0] >= frame[0] && r[1] >= frame[1] && r[2] <= frame[2] && r[3] <= frame[3]
    }

    fn label(anchor: [f32; 2], text: &str) -> MarkerLabel {
        MarkerLabel {
            anchor,
            radius: 5.5,
            look: 0,
            text: text.into(),
        }
    }

    /// A label with room everywhere goes where labels always went: above and
    /// right of its marker, clear of it.
    #[test]
    fn a_free_label_goes_above_right() {
        let r = place_labels(&free(FRAME), &[boxed([100.0, 100.0])]);
        assert_eq!(r, [[108.5, 77.5, 168.5, 91.5]]);
    }

    /// Two labels at one anchor (two turning points at one place) get two
    /// rectangles that do not overlap, both inside the frame and beside the marker.
    #[test]
    fn two_labels_at_one_anchor_do_not_overlap() {
        let a = [200.0, 150.0];
        let r = place_labels(&free(FRAME), &[boxed(a), boxed(a)]);
        assert_eq!(overlap(r[0], r[1]), 0.0, "{r:?}");
        for q in &r {
            assert!(inside(*q, FRAME), "{q:?}");
            assert!(dist_to(a, *q) < 13.0, "{q:?} is not beside its marker");
        }
    }

    /// Many labels at one anchor: no two overlap while there are candidates left.
    #[test]
    fn eight_labels_at_one_anchor_do_not_overlap() {
        let r = place_labels(&free(FRAME), &[boxed([200.0, 150.0]); 8]);
        for i in 0..r.len() {
            for j in 0..i {
                assert_eq!(overlap(r[i], r[j]), 0.0, "{i} {j}: {r:?}");
            }
        }
    }

    /// A label whose marker is at the frame's right edge (or in a corner) goes to
    /// the other side of it, inside the frame: at the right edge it had been
    /// clipped ("η = (").
    #[test]
    fn a_label_at_the_edge_stays_inside() {
        for anchor in [[398.0, 150.0], [400.0, 150.0], [398.0, 2.0], [2.0, 298.0]] {
            let [r] = place_labels(&free(FRAME), &[boxed(anchor)])[..] else {
                panic!()
            };
            assert!(inside(r, FRAME), "{anchor:?}: {r:?}");
            // not over the marker either
            assert_eq!(overlap(r, mark(anchor, 0).rect), 0.0, "{anchor:?}: {r:?}");
        }
        // at the right edge two labels at one place both stay inside, apart
        let a = [399.0, 150.0];
        let r = place_labels(&free(FRAME), &[boxed(a), boxed(a)]);
        assert!(r.iter().all(|q| inside(*q, FRAME)), "{r:?}");
        assert_eq!(overlap(r[0], r[1]), 0.0, "{r:?}");
    }

    /// In a frame too small for the candidates around the marker the label is
    /// shifted inside rather than clipped; wider than the frame, it starts at the
    /// frame's left edge.
    #[test]
    fn a_label_in_a_narrow_frame_is_shifted_inside() {
        let frame = [0.0, 0.0, 80.0, 40.0];
        let r = place_labels(&free(frame), &[boxed([40.0, 20.0])])[0];
        assert!(inside(r, frame), "{r:?}");
        let wide = LabelBox {
            size: [120.0, 14.0],
            ..boxed([40.0, 20.0])
        };
        let r = place_labels(&free(frame), &[wide])[0];
        assert_eq!(r[0], 0.0);
    }

    /// Labels keep off text already there (a legend over the data), off markers
    /// and off curves.
    #[test]
    fn labels_keep_off_text_markers_and_curves() {
        let a = [100.0, 100.0];
        let first = place_labels(&free(FRAME), &[boxed(a)])[0];
        let text = [first];
        let scene = Scene {
            text: &text,
            ..free(FRAME)
        };
        let r = place_labels(&scene, &[boxed(a)])[0];
        assert_eq!(overlap(r, pad(first)), 0.0, "{r:?}");

        let marks = [mark([first[0] + 15.0, first[1] + 7.0], 1)];
        let scene = Scene {
            marks: &marks,
            ..free(FRAME)
        };
        let r = place_labels(&scene, &[boxed(a)])[0];
        assert_eq!(overlap(r, marks[0].rect), 0.0, "{r:?}");

        // a curve rising through the places above and right of the marker
        let curves = [[[100.0, 100.0], [200.0, 0.0]]];
        let scene = Scene {
            curves: &curves,
            ..free(FRAME)
        };
        let r = place_labels(&scene, &[boxed(a)])[0];
        assert_eq!(length_inside(curves[0], r), 0.0, "{r:?}");
        assert!(dist_to(a, r) < 13.0, "{r:?}");
    }

    /// A label does not stand nearer another marker of its own kind than its own
    /// (it would be read as that one's); a marker of another kind there does not
    /// move it.
    #[test]
    fn a_label_stands_nearest_its_own_marker() {
        let a = [100.0, 100.0];
        // a turning point under the place above right
        let marks = [mark(a, 0), mark([130.0, 100.0], 0)];
        let scene = Scene {
            marks: &marks,
            ..free(FRAME)
        };
        let r = place_labels(&scene, &[boxed(a)])[0];
        assert!(r[2] <= a[0], "{r:?} reaches over the other marker");
        // a cross there instead
        let marks = [mark(a, 0), mark([130.0, 100.0], 1)];
        let scene = Scene {
            marks: &marks,
            ..free(FRAME)
        };
        let r = place_labels(&scene, &[boxed(a)])[0];
        assert_eq!(r, [108.5, 77.5, 168.5, 91.5]);
    }

    /// Where every candidate covers text, the one covering least is taken, not
    /// the first.
    #[test]
    fn with_no_free_place_the_least_covered_wins() {
        let a = [200.0, 150.0];
        // text on every candidate but the one below left, half covered
        let all: Vec<Rect> = candidates(&boxed(a)).into_iter().map(|c| c.0).collect();
        let keep = 3;
        let half = [
            all[keep][0],
            all[keep][1],
            all[keep][0] + 30.0,
            all[keep][3],
        ];
        let mut text: Vec<Rect> = all
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != keep)
            .map(|(_, r)| *r)
            .collect();
        text.push(half);
        let scene = Scene {
            text: &text,
            ..free(FRAME)
        };
        let r = place_labels(&scene, &[boxed(a)])[0];
        let covered = |r: Rect| text.iter().map(|q| overlap(r, pad(*q))).sum::<f32>();
        assert!(covered(r) < covered(all[0]), "{r:?}");
    }

    /// Markers drawn over each other share one label; a third marker away from
    /// them, and a label of another name at the same place, keep their own.
    #[test]
    fn coincident_markers_share_one_label() {
        let m = merge_coincident(&[
            label([100.0, 100.0], "η = 0.101"),
            label([250.0, 100.0], "η = 0.2"),
            label([101.5, 100.5], "η = 0.107"),
            label([100.0, 100.0], "t = 16.36 s"),
            label([120.0, 100.0], "η = 0.3"),
        ]);
        let texts: Vec<&str> = m.iter().map(|l| l.text.as_str()).collect();
        assert_eq!(
            texts,
            ["η = 0.101, 0.107", "η = 0.2", "t = 16.36 s", "η = 0.3"]
        );
        assert_eq!(m[0].anchor, [100.75, 100.25]);
        assert!(m[0].radius >= 5.5 + 0.7, "{}", m[0].radius);
        // the same text twice (a label without a name) is printed once
        let m = merge_coincident(&[label([0.0, 0.0], "a"), label([1.0, 0.0], "a")]);
        assert_eq!(m.len(), 1);
        assert_eq!(m[0].text, "a");
        let m = merge_coincident(&[label([0.0, 0.0], "a"), label([1.0, 0.0], "b")]);
        assert_eq!(m.len(), 2);
    }

    /// A label next to its marker has no leader line; one further out, or one
    /// nearer another marker like its own, has one from the marker's edge to the
    /// text.
    #[test]
    fn a_label_further_out_gets_a_leader_line() {
        let l = boxed([100.0, 100.0]);
        for (r, _) in candidates(&l).into_iter().filter(|c| c.1 == 0) {
            assert_eq!(leader(&l, r, &[]), None, "{r:?}");
        }
        // above right, two steps out: [117, 55, 177, 69]
        let (r, ring) = candidates(&l)[8];
        assert_eq!((r, ring), ([117.0, 55.0, 177.0, 69.0], 1));
        let [a, b] = leader(&l, r, &[]).expect("a leader");
        assert!((dist(a, l.anchor) - 6.5).abs() < 1e-4, "{a:?}");
        assert!((dist(b, [117.0, 69.0]) - 1.0).abs() < 1e-4, "{b:?}");
        // next to its marker, but nearer another turning point: a leader too
        let (r, _) = candidates(&l)[0];
        let marks = [mark([130.0, 100.0], 0)];
        assert!(leader(&l, r, &marks).is_some());
        let marks = [mark([130.0, 100.0], 1)];
        assert_eq!(leader(&l, r, &marks), None);
    }

    #[test]
    fn the_length_of_a_curve_inside_a_rectangle() {
        let r = [0.0, 0.0, 10.0, 10.0];
        assert_eq!(length_inside([[-5.0, 5.0], [15.0, 5.0]], r), 10.0);
        assert_eq!(length_inside([[5.0, 5.0], [5.0, 8.0]], r), 3.0);
        assert_eq!(length_inside([[-5.0, 20.0], [15.0, 20.0]], r), 0.0);
        assert!((length_inside([[-1.0, -1.0], [11.0, 11.0]], r) - 200f32.sqrt()).abs() < 1e-4);
        assert_eq!(length_inside([[f32::NAN, 0.0], [5.0, 5.0]], r), 0.0);
    }

    proptest::proptest! {
        /// The bounding-box test only sorts out segments the clipping gives 0: the
        /// placement is the same with it as without (coordinates from a coarse
        /// grid as well as anywhere, so that segments along an edge, touching a
        /// corner or of zero length come up, where rounding would show).
        #[test]
        fn a_segment_the_box_test_rejects_has_nothing_inside(
            grid in proptest::collection::vec(-3i8..=3, 8),
            fine in proptest::collection::vec(-50.0f32..50.0, 8),
            on_grid in proptest::bool::ANY,
        ) {
            let v: Vec<f32> = if on_grid {
                grid.iter().map(|&g| f32::from(g) * 10.0).collect()
            } else {
                fine
            };
            let s = [[v[0], v[1]], [v[2], v[3]]];
            let r = [v[4].min(v[5]), v[6].min(v[7]), v[4].max(v[5]), v[6].max(v[7])];
            if !may_cross(s, r) {
                proptest::prop_assert_eq!(length_inside(s, r), 0.0, "{:?} in {:?}", s, r);
            }
        }
    }

    #[test]
    fn the_box_test_keeps_a_segment_through_a_rectangle_and_drops_one_beside_it() {
        let r = [0.0, 0.0, 10.0, 10.0];
        // through, along an edge, and from a corner out
        for s in [
            [[-5.0, 5.0], [15.0, 5.0]],
            [[0.0, -5.0], [0.0, 15.0]],
            [[10.0, 10.0], [20.0, 20.0]],
        ] {
            assert!(may_cross(s, r), "{s:?}");
        }
        // beside it, above it
        assert!(!may_cross([[11.0, 0.0], [20.0, 10.0]], r));
        assert!(!may_cross([[-5.0, -1.0], [15.0, -3.0]], r));
        // a diagonal past the corner: its box meets the rectangle, so it is left
        // to the clipping, which finds nothing inside
        let past = [[8.0, -4.0], [14.0, 2.0]];
        assert!(may_cross(past, r));
        assert_eq!(length_inside(past, r), 0.0);
    }

    #[test]
    fn a_dense_curve_keeps_its_ends_and_its_shape_in_few_segments() {
        // 1001 points along a quarter circle of radius 40 (arc ≈ 63 points long)
        let pts: Vec<[f32; 2]> = (0..=1000)
            .map(|i| {
                let a = std::f32::consts::FRAC_PI_2 * i as f32 / 1000.0;
                [40.0 * a.cos(), 40.0 * a.sin()]
            })
            .collect();
        let mut segs = Vec::new();
        curve_segments(pts.iter().copied(), &mut segs);
        assert!(
            segs.len() <= 130 && segs.len() >= 100,
            "{} segments",
            segs.len()
        );
        assert_eq!(segs[0][0], pts[0]);
        assert_eq!(segs[segs.len() - 1][1], pts[1000]);
        // one connected polyline, and every point within CURVE_STEP of a vertex
        for w in segs.windows(2) {
            assert_eq!(w[0][1], w[1][0]);
        }
        for p in &pts {
            let near = segs
                .iter()
                .flatten()
                .map(|v| dist(*v, *p))
                .fold(f32::MAX, f32::min);
            assert!(
                near < CURVE_STEP,
                "{p:?} is {near} from the polyline's vertices"
            );
        }
    }

    #[test]
    fn a_non_finite_point_breaks_the_curve_and_short_runs_survive() {
        let nan = f32::NAN;
        let pts = [
            [0.0, 0.0],
            [10.0, 0.0],
            [nan, 0.0],
            [20.0, 0.0],
            [20.1, 0.0],
            [f32::INFINITY, 1.0],
            [30.0, 0.0],
        ];
        let mut segs = Vec::new();
        curve_segments(pts, &mut segs);
        // the run of a sub-step keeps its two ends; the lone point gives nothing
        assert_eq!(
            segs,
            vec![[[0.0, 0.0], [10.0, 0.0]], [[20.0, 0.0], [20.1, 0.0]]]
        );
    }
}
