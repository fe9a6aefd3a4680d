#include "widgets/graphview.h"

#include "engine/belief.h"

#include <QComboBox>
#include <QContextMenuEvent>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QGraphicsPathItem>
#include <QGraphicsRectItem>
#include <QGraphicsSimpleTextItem>
#include <QLineEdit>
#include <QMenu>
#include <QMessageBox>
#include <QPushButton>
#include <QResizeEvent>
#include <QWheelEvent>

#include <cmath>
#include <functional>

namespace evlm::widgets {

namespace {

constexpr double kNodeWidth = 150;
constexpr double kNodeHeight = 46;
constexpr double kGapX = 18;
constexpr double kGapY = 54;
constexpr std::size_t kPerRow = 6; // children of one support per row; more wrap upwards

struct Block {
    double width = kNodeWidth;
    double height = kNodeHeight;
};

bool isSupport(Relation r) {
    return r == Relation::On || r == Relation::Inside;
}

QString nodeText(const SceneNode& n) {
    QStringList parts{QString::fromStdString(n.category)};
    if (!n.color.empty()) {
        parts << QString::fromStdString(n.color);
    }
    if (n.state) {
        parts << QString::fromStdString(std::string(nameOf(*n.state)));
    }
    return QString::fromStdString(n.id) + QLatin1Char('\n') + parts.join(QStringLiteral(" · "));
}

/// OK and Cancel at the foot of a small form dialog.
QDialogButtonBox* addOkCancel(QDialog& dialog, QFormLayout* form) {
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel);
    form->addRow(buttons);
    QObject::connect(buttons, &QDialogButtonBox::accepted, &dialog, &QDialog::accept);
    QObject::connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
    return buttons;
}

std::string edgeKey(const SceneEdge& e) {
    return toText(canonical(e));
}

/// "material=wood; ripe=yes"
QString attributesText(const std::map<std::string, std::string>& attributes) {
    QStringList out;
    for (const auto& [k, v] : attributes) {
        if (k != "size") {
            out << QString::fromStdString(k + "=" + v);
        }
    }
    return out.join(QStringLiteral("; "));
}

} // namespace

QColor colorFromName(const std::string& name) {
    static const std::map<std::string, QColor> known = {
        {"red", {210, 40, 40}},      {"dark_red", {130, 20, 20}},  {"orange", {240, 140, 30}},
        {"yellow", {235, 210, 40}},  {"green", {50, 160, 60}},     {"dark_green", {20, 90, 30}},
        {"blue", {40, 80, 200}},     {"dark_blue", {20, 30, 110}}, {"purple", {130, 50, 170}},
        {"pink", {240, 120, 180}},   {"brown", {120, 75, 35}},     {"white", {245, 245, 245}},
        {"black", {20, 20, 20}},     {"grey", {140, 140, 140}},    {"gray", {140, 140, 140}},
        {"silver", {190, 190, 200}}, {"cyan", {40, 200, 210}},     {"beige", {220, 200, 160}}};
    const auto it = known.find(name);
    return it == known.end() ? QColor(160, 160, 160) : it->second;
}

SceneGraphView::SceneGraphView(QWidget* parent)
    : QGraphicsView(parent) {
    setObjectName(QStringLiteral("sceneGraphView"));
    setScene(new QGraphicsScene(this));
    scene()->setItemIndexMethod(QGraphicsScene::NoIndex); // rebuilt at every step
    setRenderHint(QPainter::Antialiasing);
    setDragMode(QGraphicsView::ScrollHandDrag);
    setTransformationAnchor(QGraphicsView::AnchorUnderMouse);
}

void SceneGraphView::setGraph(const SceneGraph& graph) {
    const GraphDiff diff = diffGraphs(m_graph, graph);
    m_changed.clear();
    m_changedEdges.clear();
    if (!m_graph.nodes.empty()) {
        m_changed.insert(diff.appeared.begin(), diff.appeared.end());
        for (const auto& c : diff.changed) {
            m_changed.insert(c.id);
        }
        for (const auto& e : diff.addedRelations) {
            m_changedEdges.insert(edgeKey(e));
        }
    }
    m_graph = graph;
    rebuild();
}

void SceneGraphView::replaceGraph(const SceneGraph& graph) {
    m_graph = graph;
    rebuild();
}

QRectF SceneGraphView::nodeRect(const std::string& id) const {
    const auto it = m_rects.find(id);
    return it == m_rects.end() ? QRectF() : it->second;
}

void SceneGraphView::setMarkedObjects(const std::set<std::string>& ids) {
    m_marked = ids;
    rebuild();
}

void SceneGraphView::rebuild() {
    QGraphicsScene* s = scene();
    s->clear();
    m_rects.clear();
    m_edgePaths.clear();
    if (m_graph.nodes.empty()) {
        auto* hint = s->addSimpleText(tr("The scene graph appears after the first frame."));
        hint->setBrush(palette().color(QPalette::Text));
        return;
    }
    // The support forest: each object's parent is what it is on or inside.
    std::map<std::string, std::string> parent;
    for (const auto& e : m_graph.edges) {
        const SceneEdge c = canonical(e);
        if (isSupport(c.relation) && !parent.count(c.from) && m_graph.contains(c.to)) {
            parent[c.from] = c.to;
        }
    }
    // A cycle (a wrong graph) must not hang the layout: drop the edge that closes it.
    for (auto& [child, p] : std::map<std::string, std::string>(parent)) {
        std::set<std::string> seen{child};
        for (std::string at = p; parent.count(at); at = parent[at]) {
            if (!seen.insert(at).second) {
                parent.erase(child);
                break;
            }
        }
    }
    std::map<std::string, std::vector<std::string>> children;
    std::vector<std::string> roots;
    for (const auto& n : m_graph.nodes) {
        if (parent.count(n.id)) {
            children[parent[n.id]].push_back(n.id);
        } else {
            roots.push_back(n.id);
        }
    }
    std::map<std::string, Block> blocks;
    std::function<Block(const std::string&)> measure = [&](const std::string& id) {
        Block b;
        const auto& kids = children[id];
        double rowsHeight = 0;
        double widest = 0;
        for (std::size_t start = 0; start < kids.size(); start += kPerRow) {
            double w = 0, h = 0;
            for (std::size_t i = start; i < std::min(kids.size(), start + kPerRow); ++i) {
                const Block k = measure(kids[i]);
                w += k.width + (i > start ? kGapX : 0);
                h = std::max(h, k.height);
            }
            widest = std::max(widest, w);
            rowsHeight += h + kGapY;
        }
        b.width = std::max(kNodeWidth, widest);
        b.height = kNodeHeight + rowsHeight;
        blocks[id] = b;
        return b;
    };
    // Places the block of `id` with its bottom-left corner at (x, bottom); y grows downwards.
    std::function<void(const std::string&, double, double)> place = [&](const std::string& id,
                                                                        double x, double bottom) {
        const Block& b = blocks[id];
        m_rects[id] =
            QRectF(x + (b.width - kNodeWidth) / 2, bottom - kNodeHeight, kNodeWidth, kNodeHeight);
        const auto& kids = children[id];
        double rowBottom = bottom - kNodeHeight - kGapY;
        for (std::size_t start = 0; start < kids.size(); start += kPerRow) {
            double w = 0, h = 0;
            const std::size_t end = std::min(kids.size(), start + kPerRow);
            for (std::size_t i = start; i < end; ++i) {
                w += blocks[kids[i]].width + (i > start ? kGapX : 0);
                h = std::max(h, blocks[kids[i]].height);
            }
            double cx = x + (b.width - w) / 2;
            for (std::size_t i = start; i < end; ++i) {
                place(kids[i], cx, rowBottom);
                cx += blocks[kids[i]].width + kGapX;
            }
            rowBottom -= h + kGapY;
        }
    };
    double x = 0;
    for (const auto& r : roots) {
        measure(r);
    }
    for (const auto& r : roots) {
        place(r, x, 0);
        x += blocks[r].width + 2 * kGapX;
    }

    const QColor text = palette().color(QPalette::Text);
    const QColor changed(240, 140, 20);
    QFont small = font();
    small.setPointSizeF(std::max(6.0, small.pointSizeF() - 1));
    for (const auto& e : m_graph.edges) {
        if (!m_rects.count(e.from) || !m_rects.count(e.to)) {
            continue;
        }
        const SceneEdge c = canonical(e);
        const bool support =
            isSupport(c.relation) && parent.count(c.from) && parent[c.from] == c.to;
        const QRectF a = m_rects[c.from];
        const QRectF b = m_rects[c.to];
        QPainterPath path;
        QPointF p0, p1;
        if (support) {
            p0 = QPointF(a.center().x(), a.bottom());
            p1 = QPointF(b.center().x(), b.top());
            path.moveTo(p0);
            path.lineTo(p1);
        } else {
            p0 = a.center();
            p1 = b.center();
            const QPointF mid = (p0 + p1) / 2 + QPointF(0, -0.25 * std::abs(p1.x() - p0.x()) - 20);
            path.moveTo(p0);
            path.quadTo(mid, p1);
        }
        const bool isNew = m_changedEdges.count(edgeKey(e)) > 0;
        QPen pen(isNew ? changed : (support ? text : QColor(120, 120, 160)), support ? 1.6 : 1.1,
                 support ? Qt::SolidLine : Qt::DashLine);
        auto* item = scene()->addPath(path, pen);
        item->setZValue(-1);
        // The arrow head at the target end.
        const QPointF tip = support ? p1 : path.pointAtPercent(0.97);
        const QPointF back = support ? p0 : path.pointAtPercent(0.90);
        const double angle = std::atan2(tip.y() - back.y(), tip.x() - back.x());
        QPolygonF head;
        head << tip << tip - QPointF(std::cos(angle - 0.4) * 9, std::sin(angle - 0.4) * 9)
             << tip - QPointF(std::cos(angle + 0.4) * 9, std::sin(angle + 0.4) * 9);
        scene()->addPolygon(head, pen, QBrush(pen.color()));
        auto* label =
            scene()->addSimpleText(QString::fromStdString(std::string(nameOf(c.relation))), small);
        label->setBrush(pen.color());
        const QPointF at = path.pointAtPercent(0.5);
        label->setPos(at - QPointF(label->boundingRect().width() / 2, 14));
        QPainterPathStroker stroker;
        stroker.setWidth(8);
        m_edgePaths.emplace_back(stroker.createStroke(path), c);
    }
    for (const auto& n : m_graph.nodes) {
        const QRectF r = m_rects[n.id];
        const bool isChanged = m_changed.count(n.id) > 0;
        const bool isMarked = m_marked.count(n.id) > 0;
        QPen border(isChanged ? changed : QColor(90, 90, 100), isChanged ? 3 : 1.2);
        if (isMarked) {
            border.setStyle(Qt::DashDotLine);
            border.setColor(QColor(200, 30, 30));
            border.setWidthF(2.5);
        }
        const bool remembered = Belief::isRemembered(n);
        if (remembered && !isChanged && !isMarked) {
            border.setStyle(Qt::DashLine);
            border.setColor(QColor(140, 140, 150));
        }
        auto* box = scene()->addRect(
            r, border, palette().color(remembered ? QPalette::AlternateBase : QPalette::Base));
        box->setToolTip(nodeToolTip(n.id));
        scene()->addRect(QRectF(r.left() + 6, r.top() + 8, 10, 10), QPen(Qt::black, 0.5),
                         colorFromName(n.color));
        auto* label = scene()->addSimpleText(nodeText(n));
        label->setBrush(text);
        label->setPos(r.left() + 22, r.top() + 5);
    }
    setSceneRect(scene()->itemsBoundingRect().adjusted(-20, -20, 20, 20));
    if (!m_userZoomed) {
        fit();
    }
}

QString SceneGraphView::nodeToolTip(const std::string& id) const {
    const SceneNode* n = m_graph.node(id);
    if (!n) {
        return {};
    }
    std::map<std::string, std::string> shown = attributesAsText(*n);
    shown.erase("size"); // the extents are the 3D view's to show
    QString belief;
    if (Belief::isRemembered(*n)) {
        const auto why = shown.find("why_unseen");
        belief =
            QLatin1Char('\n') +
            (shown["seen"] == "held" ? tr("Held by the gripper, out of view; last seen in frame %1")
                                     : tr("Remembered, not seen now; last seen in frame %1"))
                .arg(Belief::lastSeenOf(*n)) +
            (why != shown.end() ? QStringLiteral(" (%1)").arg(QString::fromStdString(why->second))
                                : QString());
        shown.erase("seen");
        shown.erase("last_seen");
        shown.erase("why_unseen");
    }
    return QString::fromStdString(n->id) + belief + QLatin1Char('\n') + attributesText(shown) +
           (m_marked.count(id) ? QLatin1Char('\n') + tr("Steps on it need approval") : QString());
}

std::set<std::string> SceneGraphView::rememberedNodes() const {
    std::set<std::string> out;
    for (const auto& n : m_graph.nodes) {
        if (Belief::isRemembered(n)) {
            out.insert(n.id);
        }
    }
    return out;
}

void SceneGraphView::fit() {
    resetTransform();
    const QRectF r = sceneRect();
    if (r.isEmpty() || viewport()->width() < 10) {
        return;
    }
    // Shrink to fit, but never blow a small graph up past its natural size.
    const double s =
        std::min({1.0, viewport()->width() / r.width(), viewport()->height() / r.height()});
    scale(s, s);
    centerOn(r.center());
}

void SceneGraphView::resizeEvent(QResizeEvent* event) {
    QGraphicsView::resizeEvent(event);
    if (!m_userZoomed) {
        fit();
    }
}

void SceneGraphView::wheelEvent(QWheelEvent* event) {
    const double f = event->angleDelta().y() > 0 ? 1.2 : 1 / 1.2;
    m_userZoomed = true;
    scale(f, f);
    event->accept();
}

std::string SceneGraphView::nodeAt(const QPoint& viewPos) const {
    const QPointF p = mapToScene(viewPos);
    for (const auto& [id, r] : m_rects) {
        if (r.contains(p)) {
            return id;
        }
    }
    return {};
}

const SceneEdge* SceneGraphView::edgeAt(const QPoint& viewPos) const {
    const QPointF p = mapToScene(viewPos);
    for (const auto& [path, e] : m_edgePaths) {
        if (path.contains(p)) {
            return &e;
        }
    }
    return nullptr;
}

void SceneGraphView::mouseDoubleClickEvent(QMouseEvent* event) {
    const std::string id = nodeAt(event->pos());
    if (m_editable && !id.empty()) {
        editNode(id);
        return;
    }
    QGraphicsView::mouseDoubleClickEvent(event);
}

void SceneGraphView::contextMenuEvent(QContextMenuEvent* event) {
    QMenu menu(this);
    const std::string id = nodeAt(event->pos());
    const SceneEdge* edge = id.empty() ? edgeAt(event->pos()) : nullptr;
    if (!id.empty()) {
        const QString qid = QString::fromStdString(id);
        menu.addAction(tr("Edit %1…").arg(qid), this, [this, id] { editNode(id); })
            ->setEnabled(m_editable);
        menu.addAction(tr("Add a relation from %1…").arg(qid), this,
                       [this, id] { addRelation(id); })
            ->setEnabled(m_editable);
        menu.addAction(tr("Remove %1").arg(qid), this,
                       [this, id] {
                           SceneNode n;
                           n.id = id;
                           emit correctionRequested({GraphCorrection::Kind::RemoveNode, n, {}});
                       })
            ->setEnabled(m_editable);
        menu.addSeparator();
        menu.addAction(m_marked.count(id) ? tr("Unmark %1 (no approval needed)").arg(qid)
                                          : tr("Mark %1: steps on it need approval").arg(qid),
                       this, [this, qid] { emit markToggled(qid); });
    } else if (edge) {
        const SceneEdge e = *edge;
        menu.addAction(tr("Remove the relation \"%1\"").arg(QString::fromStdString(toText(e))),
                       this,
                       [this, e] {
                           emit correctionRequested({GraphCorrection::Kind::RemoveEdge, {}, e});
                       })
            ->setEnabled(m_editable);
    } else {
        menu.addAction(tr("Add an object…"), this, [this] { addNode(); })->setEnabled(m_editable);
        menu.addAction(tr("Fit the graph to the panel"), this, [this] {
            m_userZoomed = false;
            fit();
        });
    }
    menu.exec(event->globalPos());
}

void SceneGraphView::editNode(const std::string& id) {
    const SceneNode* n = m_graph.node(id);
    if (!n) {
        return;
    }
    QDialog dialog(this);
    dialog.setWindowTitle(tr("Correct %1").arg(QString::fromStdString(id)));
    auto* form = new QFormLayout(&dialog);
    auto* category = new QLineEdit(QString::fromStdString(n->category));
    auto* color = new QLineEdit(QString::fromStdString(n->color));
    auto* state = new QComboBox;
    state->addItem(tr("not applicable"), QString());
    state->addItem(tr("open"), QStringLiteral("open"));
    state->addItem(tr("closed"), QStringLiteral("closed"));
    state->setCurrentIndex(!n->state ? 0 : *n->state == PartState::Open ? 1 : 2);
    auto* attributes = new QLineEdit(attributesText(n->attributes));
    attributes->setPlaceholderText(tr("key=value; key=value"));
    form->addRow(tr("Category"), category);
    form->addRow(tr("Colour"), color);
    form->addRow(tr("State"), state);
    form->addRow(tr("Attributes"), attributes);
    addOkCancel(dialog, form);
    if (dialog.exec() != QDialog::Accepted) {
        return;
    }
    SceneNode corrected = *n;
    corrected.category = category->text().trimmed().toStdString();
    corrected.color = color->text().trimmed().toStdString();
    const QString s = state->currentData().toString();
    corrected.state = s.isEmpty() ? std::nullopt : partStateFromString(s.toStdString());
    std::map<std::string, std::string> attrs; // the extents stay in corrected.size
    // What the belief says of it (remembered, since when) is no attribute of the object's.
    for (const char* belief : {"seen", "last_seen", "why_unseen"}) {
        attrs.erase(belief);
    }
    for (const QString& pair : attributes->text().split(QLatin1Char(';'), Qt::SkipEmptyParts)) {
        const auto kv = pair.split(QLatin1Char('='));
        if (kv.size() == 2 && !kv[0].trimmed().isEmpty()) {
            attrs[kv[0].trimmed().toStdString()] = kv[1].trimmed().toStdString();
        }
    }
    corrected.attributes = attrs;
    if (!isValidObjectId(corrected.category)) {
        QMessageBox::warning(this, tr("Correct %1").arg(QString::fromStdString(id)),
                             tr("The category must be one word (letters, digits, _ or -), such "
                                "as \"apple\". Nothing was changed."));
        return;
    }
    emit correctionRequested({GraphCorrection::Kind::SetNode, corrected, {}});
}

void SceneGraphView::addNode() {
    QDialog dialog(this);
    dialog.setWindowTitle(tr("Add an object the camera missed"));
    auto* form = new QFormLayout(&dialog);
    auto* id = new QLineEdit;
    id->setPlaceholderText(tr("one word, e.g. spoon_1"));
    auto* category = new QLineEdit;
    auto* color = new QLineEdit;
    form->addRow(tr("Id"), id);
    form->addRow(tr("Category"), category);
    form->addRow(tr("Colour"), color);
    addOkCancel(dialog, form);
    if (dialog.exec() != QDialog::Accepted) {
        return;
    }
    SceneNode n;
    n.id = id->text().trimmed().toStdString();
    n.category = category->text().trimmed().toStdString();
    n.color = color->text().trimmed().toStdString();
    if (!isValidObjectId(n.id) || !isValidObjectId(n.category) || m_graph.contains(n.id)) {
        QMessageBox::warning(this, tr("Add an object"),
                             tr("The id and the category must each be one word, and the id must "
                                "be new. Nothing was added."));
        return;
    }
    emit correctionRequested({GraphCorrection::Kind::AddNode, n, {}});
}

void SceneGraphView::addRelation(const std::string& from) {
    QDialog dialog(this);
    dialog.setWindowTitle(tr("Add a relation from %1").arg(QString::fromStdString(from)));
    auto* form = new QFormLayout(&dialog);
    auto* relation = new QComboBox;
    for (Relation r : allRelations()) {
        relation->addItem(QString::fromStdString(std::string(nameOf(r))), static_cast<int>(r));
    }
    auto* to = new QComboBox;
    for (const auto& n : m_graph.nodes) {
        if (n.id != from) {
            to->addItem(QString::fromStdString(n.id));
        }
    }
    form->addRow(tr("%1 is").arg(QString::fromStdString(from)), relation);
    form->addRow(tr("of / to"), to);
    addOkCancel(dialog, form)->button(QDialogButtonBox::Ok)->setEnabled(to->count() > 0);
    if (dialog.exec() != QDialog::Accepted || to->count() == 0) {
        return;
    }
    emit correctionRequested({GraphCorrection::Kind::AddEdge,
                              {},
                              {from, static_cast<Relation>(relation->currentData().toInt()),
                               to->currentText().toStdString()}});
}

} // namespace evlm::widgets
