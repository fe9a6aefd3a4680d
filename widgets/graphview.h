#pragma once

// The scene graph panel: one box per object (id, category, colour, state), the support
// relations (on, inside) as a tree that grows upwards from the table, the others as dashed
// labelled arrows; what changed since the last step is outlined. The operator corrects the
// graph from its context menu; the view only asks, the main window keeps the corrections.

#include "engine/corrections.h"

#include <QGraphicsView>
#include <QPainterPath>

#include <set>

namespace evlm::widgets {

class SceneGraphView : public QGraphicsView {
    Q_OBJECT

public:
    explicit SceneGraphView(QWidget* parent = nullptr);

    /// Shows `graph`; what differs from the graph shown before is marked as changed.
    void setGraph(const evlm::SceneGraph& graph);
    /// Shows `graph` again without marking anything (a correction, not a new step).
    void replaceGraph(const evlm::SceneGraph& graph);
    const evlm::SceneGraph& graph() const { return m_graph; }
    /// Ids of the nodes marked as new or changed at the last setGraph.
    const std::set<std::string>& changedNodes() const { return m_changed; }
    /// The scene position of a node's box, for tests and for keeping the layout in view.
    QRectF nodeRect(const std::string& id) const;
    /// What a node's tooltip says (its id, attributes, and for a remembered node since when).
    QString nodeToolTip(const std::string& id) const;
    /// Ids of the nodes drawn as remembered (the belief keeps them; this frame does not show
    /// them): a dashed, greyed box.
    std::set<std::string> rememberedNodes() const;

    void setMarkedObjects(const std::set<std::string>& ids);
    void setEditable(bool editable) { m_editable = editable; }

signals:
    void correctionRequested(const evlm::GraphCorrection& correction);
    void markToggled(const QString& id);

protected:
    void contextMenuEvent(QContextMenuEvent* event) override;
    void mouseDoubleClickEvent(QMouseEvent* event) override;
    void wheelEvent(QWheelEvent* event) override;
    void resizeEvent(QResizeEvent* event) override;

private:
    void rebuild();
    std::string nodeAt(const QPoint& viewPos) const;
    const evlm::SceneEdge* edgeAt(const QPoint& viewPos) const;
    void editNode(const std::string& id);
    void addNode();
    void addRelation(const std::string& from);

    evlm::SceneGraph m_graph;
    std::set<std::string> m_changed;
    std::set<std::string> m_changedEdges; ///< toText of canonical edges
    std::set<std::string> m_marked;
    std::map<std::string, QRectF> m_rects;
    std::vector<std::pair<QPainterPath, evlm::SceneEdge>> m_edgePaths;
    bool m_editable = true;
    bool m_userZoomed = false; ///< until the operator zooms, the graph is fitted to the panel
    void fit();
};

/// A display colour for a colour name ("dark_green"); grey when unknown.
QColor colorFromName(const std::string& name);

} // namespace evlm::widgets
