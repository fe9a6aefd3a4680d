#include "robot/detect/detections.h"

#include "engine/knowledgebase.h"
#include "engine/utf8.h"

#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <sstream>

namespace evlm::detect {

namespace {

/// Boxes without masks are one object only when they overlap this much.
constexpr double kBoxOnlyDuplicateIou = 0.9;

std::string phraseOf(const std::string& category) {
    std::string out = category;
    std::replace(out.begin(), out.end(), '_', ' ');
    return out;
}

std::string lowerWords(const std::string& text) {
    std::string out;
    out.reserve(text.size());
    for (unsigned char c : text) {
        out += std::isalnum(c) ? static_cast<char>(std::tolower(c)) : ' ';
    }
    return out;
}

std::vector<std::string> words(const std::string& text) {
    std::istringstream in(lowerWords(text));
    std::vector<std::string> out;
    for (std::string w; in >> w;) {
        out.push_back(w);
    }
    return out;
}

/// "fruits" → "fruit", "boxes" → "box", "strawberries" stays (a category of its own).
std::vector<std::string> singularForms(const std::string& w) {
    std::vector<std::string> out{w};
    if (w.size() > 3 && w.ends_with("ies"))
        out.push_back(w.substr(0, w.size() - 3) + "y");
    if (w.size() > 2 && w.ends_with("es"))
        out.push_back(w.substr(0, w.size() - 2));
    if (w.size() > 1 && w.ends_with('s'))
        out.push_back(w.substr(0, w.size() - 1));
    return out;
}

/// Whether the words of `phrase` appear in a row in `text` (both lower-case words).
bool containsPhrase(const std::vector<std::string>& text, const std::vector<std::string>& phrase) {
    if (phrase.empty() || phrase.size() > text.size())
        return false;
    for (std::size_t i = 0; i + phrase.size() <= text.size(); ++i) {
        bool all = true;
        for (std::size_t k = 0; k < phrase.size() && all; ++k) {
            const auto forms = singularForms(text[i + k]);
            all = std::find(forms.begin(), forms.end(), phrase[k]) != forms.end();
        }
        if (all)
            return true;
    }
    return false;
}

bool isPart(const std::string& phrase) {
    return std::any_of(std::begin(kPartPhrases), std::end(kPartPhrases),
                       [&](const char* p) { return phrase == p; });
}

std::string labelText(const std::string& s) {
    return "'" + validUtf8(s.substr(0, 60)) + "'";
}

} // namespace

std::string DetectorPrompt::text() const {
    std::string out;
    for (const std::string& p : phrases) {
        out += (out.empty() ? "" : " ") + p + ".";
    }
    return out;
}

std::string DetectorPrompt::phraseFor(const std::string& label) const {
    const std::string l = lowerWords(label);
    const std::vector<std::string> lw = words(l);
    if (lw.empty())
        return {};
    std::string joined;
    for (const auto& w : lw)
        joined += (joined.empty() ? "" : " ") + w;
    for (const std::string& p : phrases) {
        if (p == joined)
            return p;
    }
    // A plural, or a part of one phrase: "bananas", "bottle" of "water bottle".
    std::string found;
    for (const std::string& p : phrases) {
        const std::vector<std::string> pw = words(p);
        if (containsPhrase(lw, pw) || containsPhrase(pw, lw)) {
            if (!found.empty() && found != p)
                return {}; // stands for several
            found = p;
        }
    }
    return found;
}

DetectorPrompt detectorPrompt(const std::string& goal, const KnowledgeBase& kb,
                              std::size_t maxPhrases) {
    const std::vector<std::string> goalWords = words(goal);
    std::vector<std::string> named, furniture, others;
    // The parts end the list whatever the knowledge base calls a category ("door").
    std::set<std::string> taken(std::begin(kPartPhrases), std::end(kPartPhrases));
    const auto take = [&](std::vector<std::string>& into, const std::string& category) {
        const std::string p = phraseOf(category);
        if (taken.insert(p).second)
            into.push_back(p);
    };
    // The goal's categories, and the categories of the kinds it names ("fruits").
    for (const auto& [category, info] : kb.entries()) {
        if (containsPhrase(goalWords, words(phraseOf(category))))
            take(named, category);
    }
    for (const auto& [category, info] : kb.entries()) {
        for (const auto& kind : kb.entries()) {
            if (kind.first != category && containsPhrase(goalWords, words(phraseOf(kind.first))) &&
                kb.isA(category, kind.first)) {
                take(named, category);
            }
        }
    }
    for (const auto& entry : kb.entries()) {
        // Not a structured binding: clang 14 (the sanitizer builds) cannot capture one.
        const std::string& category = entry.first;
        const CategoryInfo& info = entry.second;
        const auto has = [&](const char* p) {
            return std::find(info.properties.begin(), info.properties.end(), p) !=
                   info.properties.end();
        };
        if (has("openable") || has("container") || has("surface"))
            take(furniture, category);
    }
    for (const auto& [category, info] : kb.entries())
        take(others, category);

    // A cut list keeps the general words ("table", "cup") before the compound ones ("coffee
    // table", "measuring cup"): a detector asked for a cup finds a measuring cup too, not
    // the other way round.
    const auto wordCount = [](const std::string& p) {
        return std::count(p.begin(), p.end(), ' ');
    };
    for (auto* list : {&furniture, &others}) {
        std::stable_sort(list->begin(), list->end(),
                         [&](const auto& a, const auto& b) { return wordCount(a) < wordCount(b); });
    }
    DetectorPrompt prompt;
    prompt.phrases = named;
    std::vector<std::string> rest = furniture;
    rest.insert(rest.end(), others.begin(), others.end());
    const std::size_t parts = std::size(kPartPhrases);
    for (const std::string& p : rest) {
        if (maxPhrases > 0 && prompt.phrases.size() + parts >= maxPhrases)
            break;
        prompt.phrases.push_back(p);
    }
    for (const char* p : kPartPhrases)
        prompt.phrases.emplace_back(p);
    return prompt;
}

double iou(const cv::Rect& a, const cv::Rect& b) {
    const double inter = (a & b).area();
    const double uni = a.area() + b.area() - inter;
    return uni > 0 ? inter / uni : 0.0;
}

cv::Mat polygonMask(const std::vector<std::vector<cv::Point2f>>& polygons, cv::Size size) {
    cv::Mat mask = cv::Mat::zeros(size, CV_8UC1);
    std::vector<std::vector<cv::Point>> rounded;
    for (const auto& poly : polygons) {
        std::vector<cv::Point> r;
        for (const cv::Point2f& p : poly) {
            if (!std::isfinite(p.x) || !std::isfinite(p.y))
                continue;
            const float x = std::clamp(p.x, -1.0f, static_cast<float>(size.width));
            const float y = std::clamp(p.y, -1.0f, static_cast<float>(size.height));
            r.emplace_back(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
        }
        if (r.size() >= 3)
            rounded.push_back(std::move(r));
    }
    if (!rounded.empty())
        cv::fillPoly(mask, rounded, cv::Scalar(255));
    return mask;
}

cv::Mat maskFromBox(const Frame& frame, const cv::Rect& boxIn, const cv::Mat& exclude,
                    bool holder) {
    const cv::Rect box = boxIn & cv::Rect(0, 0, frame.rgb.cols, frame.rgb.rows);
    cv::Mat mask = cv::Mat::zeros(frame.rgb.rows, frame.rgb.cols, CV_8UC1);
    if (box.area() <= 0)
        return mask;
    const bool excluding = !exclude.empty() && exclude.size() == mask.size();
    const auto free = [&](int v, int u) {
        return !excluding || !exclude.at<std::uint8_t>(v, u);
    };
    const auto wholeBox = [&] {
        for (int v = box.y; v < box.y + box.height; ++v)
            for (int u = box.x; u < box.x + box.width; ++u)
                if (free(v, u))
                    mask.at<std::uint8_t>(v, u) = 255;
        return mask;
    };
    if (frame.depth.empty() || frame.depth.size() != frame.rgb.size())
        return wholeBox();
    if (holder) {
        // Furniture holding other instances (a table, a cabinet): its box without them, where
        // the depth is known.
        for (int v = box.y; v < box.y + box.height; ++v) {
            const float* row = frame.depth.ptr<float>(v);
            for (int u = box.x; u < box.x + box.width; ++u)
                if (free(v, u) && row[u] > 0.0f)
                    mask.at<std::uint8_t>(v, u) = 255;
        }
        return mask;
    }
    // The object's depth: the nearer half of the depths in the box's middle third, so that
    // what shows through a hollow object (a basket, a mug's opening) does not pull it back.
    const cv::Rect middle(box.x + box.width / 3, box.y + box.height / 3, std::max(1, box.width / 3),
                          std::max(1, box.height / 3));
    std::vector<float> zs;
    for (int v = middle.y; v < middle.y + middle.height; ++v) {
        const float* row = frame.depth.ptr<float>(v);
        for (int u = middle.x; u < middle.x + middle.width; ++u) {
            if (free(v, u) && row[u] > 0.0f && std::isfinite(row[u]))
                zs.push_back(row[u]);
        }
    }
    if (zs.size() < 4)
        return wholeBox();
    std::sort(zs.begin(), zs.end());
    const float z = zs[zs.size() / 4];
    // The object reaches as far back as its box is wide at that depth (a round fruit is as
    // deep as it is wide), and never less than 3 cm.
    const CameraIntrinsics& k = frame.intrinsics;
    const double width = box.width * z / std::max(1.0, k.fx);
    const float near = z - 0.03f;
    const float far = z + static_cast<float>(std::clamp(width, 0.03, 0.25));
    cv::Mat inRange = cv::Mat::zeros(box.size(), CV_8UC1);
    for (int v = 0; v < box.height; ++v) {
        const float* row = frame.depth.ptr<float>(box.y + v);
        auto* out = inRange.ptr<std::uint8_t>(v);
        for (int u = 0; u < box.width; ++u) {
            const float d = row[box.x + u];
            out[u] = (free(box.y + v, box.x + u) && d > 0.0f && d >= near && d <= far) ? 255 : 0;
        }
    }
    // The connected part that holds most of the middle.
    cv::Mat labels;
    const int n = cv::connectedComponents(inRange, labels, 8, CV_32S);
    std::vector<int> inMiddle(static_cast<std::size_t>(n), 0);
    const cv::Rect local(middle.x - box.x, middle.y - box.y, middle.width, middle.height);
    for (int v = local.y; v < local.y + local.height; ++v) {
        for (int u = local.x; u < local.x + local.width; ++u) {
            const int l = labels.at<int>(v, u);
            if (l > 0)
                ++inMiddle[static_cast<std::size_t>(l)];
        }
    }
    const auto best = std::max_element(inMiddle.begin() + 1, inMiddle.end());
    if (best == inMiddle.end() || *best == 0)
        return wholeBox();
    const int keep = static_cast<int>(best - inMiddle.begin());
    cv::Mat part = labels == keep;
    part.copyTo(mask(box));
    return mask;
}

cv::Mat decodeCocoRle(const nlohmann::json& seg) {
    if (!seg.is_object())
        throw DetectorError("segmentation is not an object {size, counts}");
    const auto size = seg.find("size");
    if (size == seg.end() || !size->is_array() || size->size() != 2 ||
        !(*size)[0].is_number_integer() || !(*size)[1].is_number_integer()) {
        throw DetectorError("segmentation.size is not [height, width]");
    }
    const long long h = (*size)[0].get<long long>();
    const long long w = (*size)[1].get<long long>();
    if (h <= 0 || w <= 0 || h > 8192 || w > 8192) {
        throw DetectorError("segmentation.size [" + std::to_string(h) + ", " + std::to_string(w) +
                            "] is no image size (1 to 8192 each)");
    }
    const auto counts = seg.find("counts");
    if (counts == seg.end())
        throw DetectorError("segmentation has no counts");
    std::vector<long long> runs;
    if (counts->is_string()) {
        // pycocotools' rleFrString: 5 bits a character from '0', a continuation bit, sign
        // extension on the last; from the third on, each run is a difference to the one two
        // before it.
        const std::string& s = counts->get_ref<const std::string&>();
        std::size_t p = 0;
        while (p < s.size()) {
            long long x = 0;
            int k = 0;
            bool more = true;
            while (more) {
                if (p >= s.size())
                    throw DetectorError("segmentation.counts ends inside a number");
                const int c = static_cast<unsigned char>(s[p]) - 48;
                if (c < 0 || c > 63) {
                    throw DetectorError("segmentation.counts has a character (code " +
                                        std::to_string(static_cast<unsigned char>(s[p])) +
                                        ") outside COCO's run-length alphabet");
                }
                if (k > 11)
                    throw DetectorError("segmentation.counts has a number too large");
                x |= static_cast<long long>(c & 0x1f) << (5 * k);
                more = (c & 0x20) != 0;
                ++p;
                ++k;
                if (!more && (c & 0x10))
                    x |= -1LL << (5 * k);
            }
            if (runs.size() > 2)
                x += runs[runs.size() - 2];
            runs.push_back(x);
        }
    } else if (counts->is_array()) {
        for (const auto& c : *counts) {
            if (!c.is_number_integer())
                throw DetectorError("segmentation.counts holds something other than whole numbers");
            runs.push_back(c.get<long long>());
        }
    } else {
        throw DetectorError("segmentation.counts is neither a string nor a list of numbers");
    }
    const long long total = h * w;
    long long sum = 0;
    for (long long r : runs) {
        if (r < 0)
            throw DetectorError("segmentation.counts has a negative run");
        sum += r;
        if (sum > total)
            break;
    }
    if (sum != total) {
        throw DetectorError("segmentation.counts covers " + std::to_string(sum) +
                            " pixels, not the " + std::to_string(total) + " of its size [" +
                            std::to_string(h) + ", " + std::to_string(w) + "]");
    }
    // Column-major: run over x, then down each column. Fill the transposed mask row-wise.
    cv::Mat transposed = cv::Mat::zeros(static_cast<int>(w), static_cast<int>(h), CV_8UC1);
    auto* data = transposed.ptr<std::uint8_t>(0);
    long long at = 0;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        if (i % 2 == 1)
            std::fill(data + at, data + at + runs[i], std::uint8_t{255});
        at += runs[i];
    }
    cv::Mat mask;
    cv::transpose(transposed, mask);
    return mask;
}

nlohmann::json encodeCocoRle(const cv::Mat& maskIn) {
    cv::Mat mask;
    cv::transpose(maskIn != 0, mask);
    std::vector<long long> runs;
    const auto* data = mask.ptr<std::uint8_t>(0);
    const std::size_t n = mask.total();
    bool inside = false;
    long long run = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const bool v = data[i] != 0;
        if (v != inside) {
            runs.push_back(run);
            run = 0;
            inside = v;
        }
        ++run;
    }
    runs.push_back(run);
    std::string s;
    for (std::size_t i = 0; i < runs.size(); ++i) {
        long long x = runs[i];
        if (i > 2)
            x -= runs[i - 2];
        bool more = true;
        while (more) {
            int c = static_cast<int>(x & 0x1f);
            x >>= 5;
            more = (c & 0x10) ? x != -1 : x != 0;
            if (more)
                c |= 0x20;
            s += static_cast<char>(c + 48);
        }
    }
    return {{"size", {maskIn.rows, maskIn.cols}}, {"counts", s}};
}

namespace {

/// An instance on its way through the checks: the detection and its box in the frame.
struct Kept {
    Detection d;
    cv::Rect box;
};

using Note = std::function<void(std::string)>;

/// The instances asked for, with their boxes clamped to the frame and the masks the server
/// gave; what is not asked for, too weak or outside the image is dropped with a note, and what
/// cannot be used at all (a box that is no numbers, a mask of another size) ends the call.
std::vector<Kept> admitted(std::vector<RawInstance>& raw, const Frame& frame,
                           const DetectorPrompt& prompt, const DetectionLimits& limits,
                           const std::string& server, const Note& note) {
    const int W = frame.rgb.cols, H = frame.rgb.rows;
    std::vector<Kept> kept;
    for (std::size_t i = 0; i < raw.size(); ++i) {
        RawInstance& r = raw[i];
        const std::string phrase = prompt.phraseFor(r.label);
        if (phrase.empty()) {
            note("dropped " + labelText(r.label) + ": not a phrase of the prompt");
            continue;
        }
        if (!std::isfinite(r.score) || r.score < limits.boxThreshold) {
            note("dropped " + labelText(r.label) + ": score " + std::to_string(r.score) +
                 " below the box threshold");
            continue;
        }
        if (!std::isfinite(r.x0) || !std::isfinite(r.y0) || !std::isfinite(r.x1) ||
            !std::isfinite(r.y1)) {
            throw DetectorError(server + " gave instance " + std::to_string(i) + " (" +
                                labelText(r.label) + ") a box that is not numbers");
        }
        if (r.x1 < r.x0)
            std::swap(r.x0, r.x1);
        if (r.y1 < r.y0)
            std::swap(r.y0, r.y1);
        const int x0 = static_cast<int>(std::floor(std::clamp(r.x0, 0.0, double(W))));
        const int y0 = static_cast<int>(std::floor(std::clamp(r.y0, 0.0, double(H))));
        const int x1 = static_cast<int>(std::ceil(std::clamp(r.x1, 0.0, double(W))));
        const int y1 = static_cast<int>(std::ceil(std::clamp(r.y1, 0.0, double(H))));
        if (x1 - x0 < 1 || y1 - y0 < 1) {
            note("dropped " + labelText(r.label) + ": its box lies outside the image");
            continue;
        }
        if (r.x0 < -1 || r.y0 < -1 || r.x1 > W + 1 || r.y1 > H + 1)
            note("clamped the box of " + labelText(r.label) + " to the image");
        Kept k;
        k.box = cv::Rect(x0, y0, x1 - x0, y1 - y0);
        if (!r.mask.empty()) {
            if (r.mask.rows != H || r.mask.cols != W) {
                throw DetectorError(server + " gave " + labelText(r.label) + " a mask of " +
                                    std::to_string(r.mask.cols) + "x" +
                                    std::to_string(r.mask.rows) + " for an image of " +
                                    std::to_string(W) + "x" + std::to_string(H) +
                                    "; the server must answer masks of the image it was sent");
            }
            k.d.mask = r.mask != 0;
        }
        k.d.label = phrase;
        k.d.score = r.score;
        kept.push_back(std::move(k));
    }
    return kept;
}

/// Class-agnostic suppression: one object seen twice under two labels is one object, the
/// better-scored label wins. With masks the masks decide (bread on a plate has nearly the
/// plate's box, not its mask); without, the boxes.
std::vector<Kept> withoutDuplicates(std::vector<Kept> kept, const DetectionLimits& limits,
                                    const Note& note) {
    const auto overlap = [](const Kept& a, const Kept& b) {
        const double boxes = iou(a.box, b.box);
        if (a.d.mask.empty() || b.d.mask.empty() || boxes <= 0.0)
            return boxes;
        const cv::Rect both = a.box | b.box;
        const double inter = cv::countNonZero(a.d.mask(both) & b.d.mask(both));
        const double uni = cv::countNonZero(a.d.mask(both) | b.d.mask(both));
        return uni > 0 ? inter / uni : 0.0;
    };
    std::stable_sort(kept.begin(), kept.end(),
                     [](const Kept& a, const Kept& b) { return a.d.score > b.d.score; });
    std::vector<Kept> unique;
    for (Kept& k : kept) {
        const bool part = isPart(k.d.label);
        const auto dup = std::find_if(unique.begin(), unique.end(), [&](const Kept& u) {
            // Boxes alone are a weaker sign: a loaf on a plate has nearly the plate's box.
            const bool masks = !u.d.mask.empty() && !k.d.mask.empty();
            return isPart(u.d.label) == part &&
                   overlap(u, k) > (masks ? limits.duplicateIou
                                          : std::max(limits.duplicateIou, kBoxOnlyDuplicateIou));
        });
        if (dup != unique.end()) {
            note("dropped " + labelText(k.d.label) + ": the same box as " +
                 labelText(dup->d.label));
            continue;
        }
        unique.push_back(std::move(k));
    }
    return unique;
}

/// Masks for instances known by their box alone, the smallest first: what a smaller box
/// already holds is not a larger one's (the banana is not the table), and furniture that holds
/// other instances takes what is left of its box.
void maskBoxesAlone(std::vector<Kept>& unique, const Frame& frame) {
    std::vector<std::size_t> order(unique.size());
    for (std::size_t i = 0; i < order.size(); ++i)
        order[i] = i;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        return unique[a].box.area() < unique[b].box.area();
    });
    cv::Mat claimed = cv::Mat::zeros(frame.rgb.rows, frame.rgb.cols, CV_8UC1);
    for (const Kept& k : unique) {
        if (!k.d.mask.empty() && !isPart(k.d.label))
            cv::bitwise_or(claimed, k.d.mask, claimed);
    }
    for (std::size_t i : order) {
        Kept& k = unique[i];
        if (!k.d.mask.empty())
            continue;
        bool holds = false;
        for (const Kept& other : unique) {
            if (&other != &k && !isPart(other.d.label) && other.box.area() < k.box.area() &&
                (other.box & k.box).area() >= 0.8 * other.box.area())
                holds = true;
        }
        k.d.mask = maskFromBox(frame, k.box, isPart(k.d.label) ? cv::Mat() : claimed, holds);
        if (!isPart(k.d.label))
            cv::bitwise_or(claimed, k.d.mask, claimed);
    }
}

/// Each mask clipped to its box (the box is the detection), the box then tight around the mask;
/// an object whose mask is too small to be one is dropped.
std::vector<Kept> clippedToBoxes(std::vector<Kept> unique, const Frame& frame,
                                 const DetectionLimits& limits, const Note& note) {
    std::vector<Kept> masked;
    for (Kept& k : unique) {
        cv::Mat clip = cv::Mat::zeros(frame.rgb.rows, frame.rgb.cols, CV_8UC1);
        clip(k.box).setTo(255);
        cv::bitwise_and(k.d.mask, clip, k.d.mask);
        const int pixels = cv::countNonZero(k.d.mask);
        if (pixels < limits.minPixels && !isPart(k.d.label)) {
            note("dropped " + labelText(k.d.label) + ": its mask has " + std::to_string(pixels) +
                 " pixels");
            continue;
        }
        const cv::Rect tight = pixels > 0 ? cv::boundingRect(k.d.mask) : k.box;
        k.d.box = ImageBox{tight.x, tight.y, tight.width, tight.height};
        k.box = tight;
        masked.push_back(std::move(k));
    }
    return masked;
}

/// Parts (a handle, a door) join the furniture whose box holds most of them, the smallest such
/// furniture first (a drawer before its cabinet); the objects are what comes back.
std::vector<Detection> partsJoined(std::vector<Kept> unique, const Note& note) {
    std::vector<std::size_t> objects;
    for (std::size_t i = 0; i < unique.size(); ++i) {
        if (!isPart(unique[i].d.label))
            objects.push_back(i);
    }
    for (Kept& k : unique) {
        if (!isPart(k.d.label))
            continue;
        std::size_t best = unique.size();
        double bestShare = 0.5;
        for (std::size_t i : objects) {
            const double share =
                static_cast<double>((unique[i].box & k.box).area()) / std::max(1, k.box.area());
            if (share > bestShare + 1e-9 || (best < unique.size() && share >= bestShare - 1e-9 &&
                                             unique[i].box.area() < unique[best].box.area())) {
                best = i;
                bestShare = share;
            }
        }
        if (best == unique.size()) {
            note("dropped " + labelText(k.d.label) + ": on no furniture the detector found");
            continue;
        }
        cv::bitwise_or(unique[best].d.mask, k.d.mask, unique[best].d.mask);
        const cv::Rect r = cv::boundingRect(unique[best].d.mask);
        unique[best].d.box = ImageBox{r.x, r.y, r.width, r.height};
        unique[best].box = r;
    }
    std::vector<Detection> out;
    for (std::size_t i : objects)
        out.push_back(std::move(unique[i].d));
    return out;
}

} // namespace

std::vector<Detection> checkedDetections(std::vector<RawInstance> raw, const Frame& frame,
                                         const DetectorPrompt& prompt,
                                         const DetectionLimits& limits, const std::string& server,
                                         CheckReport* report) {
    const Note note = [report](std::string text) {
        if (report)
            report->notes.push_back(std::move(text));
    };
    std::vector<Kept> unique =
        withoutDuplicates(admitted(raw, frame, prompt, limits, server, note), limits, note);
    maskBoxesAlone(unique, frame);
    return partsJoined(clippedToBoxes(std::move(unique), frame, limits, note), note);
}

} // namespace evlm::detect
